// Output files (SPEC §11): the pictures that commands draw (`--png`, `--svg`) and the
// directories they fill (`generate --out`, `demo --dir`). One check for all of them:
// - never the store or its -wal/-shm, compared by file identity (st_dev and st_ino, links
//   followed), so a hard link or a symlink to the store counts as the store;
// - an existing file or directory is overwritten only when placekb made it: a picture
//   carries placekb's mark (a PNG tEXt chunk "Software" = "placekb", an SVG comment
//   `<!-- placekb -->`), a directory a marker file that lists the files placekb wrote;
// - anything else is refused (Error Conflict, naming the file and what is there) unless
//   the command was given --replace; the command reports what it replaced.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace placekb::output {

// The mark of a picture placekb drew.
inline constexpr std::string_view kPngKeyword = "Software";
inline constexpr std::string_view kPngText = "placekb";
inline constexpr std::string_view kSvgComment = "<!-- placekb -->";

// The bytes of a PNG file with the mark's tEXt chunk right after its IHDR chunk.
// Error(Internal) when png does not start with a PNG signature and an IHDR chunk.
std::string mark_png(std::string png);
// An SVG document with the mark comment after its XML declaration (at its start without one).
std::string mark_svg(std::string svg);
// Whether the file at p carries the mark: a PNG whose tEXt chunks before its image data
// hold it, an SVG holding the comment in its first 1 KiB.
bool has_mark(const std::filesystem::path& p);

// What is at p, in words for a message: "a SQLite database", "a PNG image not drawn by
// placekb", "a directory", "an empty file", "a file of 12 bytes", ...
std::string describe(const std::filesystem::path& p);

// Whether a and b both exist and are one file (st_dev and st_ino, links followed).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// Whether p is the store at store_path or its -wal or -shm file (by identity). The store's
// journal files are looked for beside store_path and beside the file it links to.
bool is_store_file(const std::filesystem::path& p, const std::string& store_path);

struct PictureTarget {
  std::string option;  // "--png": named in the messages
  std::string path;
};

// Checks the pictures a command is about to draw, before it does anything else:
// Error(Conflict) for the store or its -wal/-shm (even with replace), for a directory or
// another file that is not a regular file, and, unless replace, for an existing file
// without placekb's mark; Error(Usage) when two options name one file. Returns the line
// to report (on stderr, after drawing) for each existing file that will be overwritten:
// "replaced costmap.png (a picture placekb drew earlier)".
std::vector<std::string> check_pictures(const std::vector<PictureTarget>& targets,
                                        const std::string& store_path, bool replace);

// A directory a command fills and marks as its own: a marker file inside it lists, one
// per line after a comment line, the files (relative to the directory) the command wrote.
struct MarkedDir {
  std::filesystem::path dir;
  std::string marker;   // file name inside dir: ".placekb-demo", ".placekb-generate"
  std::string command;  // "demo", "generate": named in the marker and the messages
  std::string option;   // "--dir", "--out": named in the messages
};

// Whether a file name is a directory marker's (".placekb-demo", ".placekb-generate", and
// their ".tmp" while written): `ingest DIR` passes over these without a word.
inline bool is_marker_name(std::string_view filename) {
  return filename.starts_with(".placekb-");
}

// Makes d.dir ready for the command's files. Error(Conflict) when it exists and is not a
// directory, or when it holds anything, has no marker and earlier(dir) (when given) does
// not accept it, unless replace: the message names what is there and the way out. An
// earlier run's files (those its marker lists) are deleted; nothing else is. Leaves an
// empty marker. Returns what it did, one line each, for the command's report.
std::vector<std::string> prepare_dir(
    const MarkedDir& d, bool replace,
    const std::function<bool(const std::filesystem::path&)>& earlier = {});

// Records files (relative to d.dir) as the command's, before it writes them, so that an
// interrupted run is cleaned up by the next.
void write_marker(const MarkedDir& d, const std::vector<std::string>& files);

// The files (relative to d.dir) the marker lists; plain relative paths inside the
// directory only.
std::vector<std::string> read_marker(const MarkedDir& d);

// A report line when some of files (relative to d.dir) exist already (someone else's,
// under --replace): "replacing 2 existing files in out: a.json, b.json"; "" when none do.
std::string note_existing(const MarkedDir& d, const std::vector<std::string>& files);

}  // namespace placekb::output
