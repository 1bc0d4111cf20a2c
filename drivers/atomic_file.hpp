#pragma once
// Files of a run folder are replaced whole: written under a temporary name in
// the same folder, flushed to disk (fsync), then renamed over the target.
// rename() within one file system is atomic, so a reader (or a run killed at
// any instant) sees either the complete old file or the complete new one,
// never a torn mix. A leftover temporary is the only trace a kill can leave.
#include <functional>
#include <string>

namespace coagflow::io {

// Write `content` to `path` atomically (temporary + fsync + rename + fsync of
// the folder). Throws std::runtime_error naming the path and the OS reason.
void write_text_atomic(const std::string& path, const std::string& content);

// The general form used by every whole-file writer: `write_tmp(tmp_path)`
// must create the complete file at tmp_path; it is then fsynced and renamed
// to `path`. `before_rename(tmp_path)`, when given, runs just before the
// rename (tests use it to see that the old file is still intact). On any
// exception the temporary is removed, the old file is untouched, and the
// exception propagates.
void replace_file_atomically(const std::string& path, const std::string& tmp_path,
                             const std::function<void(const std::string& tmp_path)>& write_tmp,
                             const std::function<void(const std::string& tmp_path)>& before_rename = {});

// fsync a file (or folder) by path; throws on failure.
void fsync_path(const std::string& path);

// The folder part of a path ("." when there is none).
std::string parent_folder(const std::string& path);

}  // namespace coagflow::io
