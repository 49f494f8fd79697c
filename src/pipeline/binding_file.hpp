// A target's binding (TransferSetup::Binding) as a file of the setup cache, so that every
// process of a batch (every chunk on a farm) reads what the first one bound rather than binding
// the target again: its vectors and maps as they are in memory, behind a header of their counts.
// The file is the cache's own, read only where it was made (the fingerprint names the device),
// and checked against its length; one that does not read is bound again.
#pragma once

#include <string>

#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline::detail {

// Written to a temporary beside `path` and renamed into place; false (nothing left behind)
// when it cannot be written.
bool write_binding_file(const std::string& path, const TransferSetup::Binding& b);

// False when the file is missing or not a whole binding.
bool read_binding_file(const std::string& path, TransferSetup::Binding& b);

}  // namespace furrow::pipeline::detail
