#pragma once
/// Writing output files atomically: content goes to a temporary file beside the target, which is
/// renamed over the target only when everything was written. A failure leaves no partial file.
#include <functional>
#include <ostream>
#include <string>

namespace dupin {

/// Calls `write(stream)` on a temporary file next to `path`, then renames it to `path`.
/// Throws OutputError (and removes the temporary) if the file cannot be created or written, or if
/// `write` throws (the exception is rethrown after clean-up).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// A temporary path next to `path` (same folder, so that rename is atomic), unique per process.
std::string temporaryPathFor(const std::string& path);

/// Renames `from` to `to`, throwing OutputError on failure (and removing `from`).
void commitTemporary(const std::string& from, const std::string& to);

} // namespace dupin
