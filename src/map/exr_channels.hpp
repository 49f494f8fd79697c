// Private to the map layer: how furrow's layers are named as OpenEXR channels (exr_io.hpp,
// "Layers"), shared by the whole-file I/O, the row reader and the tile writer.
#pragma once

#include <OpenEXR/ImfChannelList.h>

#include <string>
#include <vector>

namespace furrow::map::detail {

// 'text', for values in messages.
std::string quoted(const std::string& s);

// "layer 's1'", or a description of the main layer's accepted channel names.
std::string layer_label(const std::string& layer);

// The channels a layer of `channels` channels is written as: s1.x s1.y ..., or R G B A (Y).
std::vector<std::string> channel_names_for_write(const std::string& layer, int channels);

// Throws InputError naming `path` unless `name` is a valid layer name to write.
void check_layer_name(const std::string& path, const std::string& name);

// The channels that make up a layer in `list`, in map channel order; empty when absent.
std::vector<std::string> find_layer_channels(const Imf::ChannelList& list,
                                             const std::string& layer);

// The layer names present in `list` ("" for the main layer), in channel order.
std::vector<std::string> layers_of(const Imf::ChannelList& list);

// "R, G, B, s1.x, ..." (the first 24), or "none", for messages.
std::string join_channels(const Imf::ChannelList& list);

}  // namespace furrow::map::detail
