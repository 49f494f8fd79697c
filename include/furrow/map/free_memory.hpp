// Handing the allocator's free pages back to the system.
//
// Why: the furrow command allocates with jemalloc, set to keep the pages it frees for reuse and
// never to purge them (tools/furrow/malloc_conf.cpp: each new map would otherwise fault its pages
// in again). Within a phase that reuse is what makes it fast; across phases it adds up: the pages
// of one expression's extraction, freed in sizes the next does not ask for, stayed the process's,
// and a setup at 8192 (a float map of 4 channels is 1 GB) grew past 24 GB. So what is free is
// returned at a phase's end (an expression extracted, a binding made, the setup done), and
// during the examples' extraction before each whole map once it is a large share of the machine;
// not in a take's frames, whose reuse is what makes them fast (purged there too, a take at 4096
// ran 4.25 s a frame against 3.59).
#pragma once

namespace furrow::map {

// Purges every arena's free pages where the process's allocator is jemalloc; nothing elsewhere
// (glibc already returns large blocks on free; the sanitizers bring their own allocator).
void return_free_memory();

// return_free_memory() where the free pages the allocator holds are more than an eighth of the
// machine's memory (2.75 GB on 22 GB), so that steps which reuse their sizes keep them; true if
// it purged.
bool return_free_memory_if_much();

// While one is alive (pipeline::bake_and_extract holds one), each whole map (32 MB or more) is
// allocated after return_free_memory_if_much(): the 8192 setup of the README then peaked at
// 15 to 16.4 GB, against 20.2 GB with the purges at its phases' ends alone.
class FreeMemoryBeforeMaps {
 public:
  FreeMemoryBeforeMaps();
  ~FreeMemoryBeforeMaps();
  FreeMemoryBeforeMaps(const FreeMemoryBeforeMaps&) = delete;
  FreeMemoryBeforeMaps& operator=(const FreeMemoryBeforeMaps&) = delete;
};

}  // namespace furrow::map
