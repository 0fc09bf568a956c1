#pragma once
// Whole-file reads and the search for data files that ship with shoal (maps).

#include <string>

namespace shoal {

// Reads a file into a string; FileError naming the path when it cannot be opened.
std::string read_text_file(const std::string& path);

// Resolves a shipped map name such as "fish_maze.txt": an existing path is returned as is;
// otherwise $SHOAL_MAPS_DIR, the source tree's maps/ and the installed share/shoal/maps are tried
// in that order. FileError listing the places tried when none has it.
std::string find_map_file(const std::string& name);

}  // namespace shoal
