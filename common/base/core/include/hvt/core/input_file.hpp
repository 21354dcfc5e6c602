#pragma once
/// Reading a file the user named (a config, a recording, a model): one code path that refuses
/// what is not a readable text file with one line naming the flag and the file, so a directory,
/// a binary file or an unreadable path never reaches a parser (whose messages would quote raw
/// bytes) and never surfaces as a library's exception text.

#include <string>
#include <string_view>

namespace hvt::core {

/// At most `max` characters of `s` with every byte outside printable ASCII shown as '?', and
/// "..." when cut: safe to put into an error message, a log line or JSON.
std::string Printable(std::string_view s, std::size_t max = 40);

/// The whole content of `path`. Throws InputError "<what>: '<path>' ..." when the path does not
/// exist, is a directory or not a regular file, cannot be read, or is not text (a NUL byte, or
/// bytes that are not UTF-8, in its first 64 KiB; the message then shows at most 40 printable
/// characters of the start). `what` names the flag or key ("--config", "--reference").
std::string ReadTextFile(const std::string& path, const std::string& what);

/// Throws like ReadTextFile without reading the whole file (for files a library opens itself).
void CheckTextFile(const std::string& path, const std::string& what);

}  // namespace hvt::core
