// Output files written atomically: the content goes to a temporary file beside the target (same
// directory, so the rename cannot cross file systems), every write is checked, the file is
// flushed and fsynced, then renamed over the target. A failed or killed run therefore leaves
// either the previous file or the complete new one, never a truncated file. Every writer of the
// library (results, trajectories, evaluations, missions, experiment files) goes through here.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace uavplan {

// Replaces path by content. On any failure the temporary is removed, path is left as it was,
// and IoError names the path and the system's reason (e.g. "No space left on device").
void write_file_atomic(const std::string& path, std::string_view content);

// For writers that insist on writing to a path themselves (GDAL/OGR drivers): write(temp) must
// create the file temp (a fresh name in the same directory, ending like path, so that drivers
// choosing by extension choose the same). It is then fsynced and renamed over path; on failure
// (write throws, or leaves no file) the temporary is removed and the exception is passed on.
void write_file_atomic_via(const std::string& path,
                           const std::function<void(const std::string& temp_path)>& write);

// Before a long computation: InputError(field) when a file at path could not be written: its
// directory is missing or not writable, or path names a directory or a special file.
void check_output_file(const std::string& path, const std::string& field);
// The same for an output directory, which is created (with its parents) when missing.
void check_output_dir(const std::string& dir, const std::string& field);

}  // namespace uavplan
