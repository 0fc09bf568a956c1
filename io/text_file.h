#pragma once
// Whole-file reads and writes, and the search for data files that ship with shoal (maps).

#include <string>

namespace shoal {

// Reads a file into a string; FileError naming the path when it cannot be opened.
std::string read_text_file(const std::string& path);

// Writes text to path through a temporary file, fsync and rename: readers (and a crash) see the
// old content or the new, never a mix. FileError naming the path on failure. The temporary file
// is path + kAtomicTempMarker + the writer's pid; one left behind is a write a kill interrupted.
void write_file_atomically(const std::string& path, const std::string& text);
inline constexpr const char* kAtomicTempMarker = ".tmp.";

// Resolves a shipped map name such as "fish_maze.txt": an existing path is returned as is;
// otherwise $SHOAL_MAPS_DIR, the source tree's maps/ and the installed share/shoal/maps are tried
// in that order. FileError listing the places tried when none has it.
std::string find_map_file(const std::string& name);

}  // namespace shoal
