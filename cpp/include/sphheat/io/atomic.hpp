#pragma once
/// \file io_atomic.hpp
/// Whole-file writes that a killed run cannot leave half done.

#include <string>

namespace sphheat {

/// Writes `content` to `path` atomically: to a temporary file in the same folder, flushed, then
/// renamed over `path`. \throws std::runtime_error naming the path when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& content);

/// Creates `dir` (and parents) if needed and checks it is writable.
/// \throws std::invalid_argument naming the folder otherwise.
void prepare_output_dir(const std::string& dir);

}  // namespace sphheat
