#pragma once
/// \file corners_file.h
/// Per-file quadrilateral corners for batch indexing (`conformod index add --corners-file F`).
///
/// Format: UTF-8 text, one mesh per line, `KEY<TAB or spaces>CORNERS`, where
///  - KEY is a mesh path (as given on the command line, or its absolute form) or just its file name
///    (basename); a path match wins over a basename match;
///  - CORNERS is `p1,p2,p3,p4` (0-based input vertex ids, cyclic order along the boundary, either direction)
///    or `auto`.
/// Blank lines and lines starting with `#` are ignored. KEY may not contain whitespace. A key may appear once.
/// Meshes without a line use automatic corners (disks) or need none (annuli, circle domains).
///
///     # face scans, corners picked in the viewer
///     disk_face_bff.obj	610,106,2303,14923
///     /data/scans/cow.obj	auto

#include <array>
#include <map>
#include <optional>
#include <string>

namespace conformod {

using CornerIds = std::array<long long, 4>;

/// "p1,p2,p3,p4" → ids; "auto" → nullopt. \throw InvalidRequestError (InvalidValue) about the request field
/// `field` for anything else.
std::optional<CornerIds> parseCornerList(const std::string& text, const std::string& field = "corners");

/// "auto" or "p1,p2,p3,p4".
std::string cornerListToString(const std::optional<CornerIds>& corners);

class CornersFile {
 public:
  CornersFile() = default;
  /// \throw InvalidInputError if the file cannot be read or a line is malformed (message names file:line).
  static CornersFile read(const std::string& path);
  /// Same, from text; `sourceName` names the source in messages.
  static CornersFile parse(const std::string& text, const std::string& sourceName);

  /// The line for a mesh path, if any: exact key, then absolute path, then basename.
  /// Returns nullptr when no line matches; otherwise the corners (nullopt meaning `auto`).
  const std::optional<CornerIds>* find(const std::string& meshPath) const;
  std::size_t size() const { return byKey_.size(); }

 private:
  std::map<std::string, std::optional<CornerIds>> byKey_;
};

}  // namespace conformod
