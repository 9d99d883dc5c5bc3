#include "base/output_file.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <system_error>

#include "base/error.h"

namespace placekb::output {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPngSignature = "\x89PNG\r\n\x1a\n";
constexpr std::string_view kSqliteHeader{"SQLite format 3\0", 16};

// CRC-32 as the PNG specification defines it (polynomial 0xEDB88320, reflected).
uint32_t crc32(std::string_view bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_u32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xFF));
}

uint32_t get_u32(std::string_view s, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

// The first n bytes of the file at p (fewer when it is shorter; "" when unreadable).
std::string head(const fs::path& p, size_t n) {
  std::ifstream in(p, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
  return s;
}

// Whether the PNG bytes hold the mark in a tEXt chunk before the image data.
bool png_marked(std::string_view png) {
  std::string want(kPngKeyword);
  want.push_back('\0');
  want += kPngText;
  size_t at = kPngSignature.size();
  while (at + 8 <= png.size()) {
    const uint32_t len = get_u32(png, at);
    const std::string_view type = png.substr(at + 4, 4);
    if (type == "IDAT" || type == "IEND") return false;
    if (at + 8 + len > png.size()) return false;
    if (type == "tEXt" && png.substr(at + 8, len) == want) return true;
    at += 12 + static_cast<size_t>(len);
  }
  return false;
}

std::string size_text(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  if (ec) return "";
  return fmt::format("{} byte{}", n, n == 1 ? "" : "s");
}

std::string normal_name(const fs::path& p) {
  std::error_code ec;
  auto c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? p.lexically_normal().string() : c.string();
}

}  // namespace

std::string mark_png(std::string png) {
  if (png.size() < kPngSignature.size() + 8 ||
      png.compare(0, kPngSignature.size(), kPngSignature) ||
      png.compare(kPngSignature.size() + 4, 4, "IHDR"))
    throw Error(Error::Kind::Internal, "mark_png: not a PNG image with an IHDR chunk");
  const size_t ihdr_end = kPngSignature.size() + 12 + get_u32(png, kPngSignature.size());
  if (ihdr_end > png.size())
    throw Error(Error::Kind::Internal, "mark_png: the PNG image's IHDR chunk is cut short");
  std::string body = "tEXt";
  body += kPngKeyword;
  body.push_back('\0');
  body += kPngText;
  std::string chunk;
  put_u32(chunk, static_cast<uint32_t>(body.size() - 4));
  chunk += body;
  put_u32(chunk, crc32(body));
  png.insert(ihdr_end, chunk);
  return png;
}

std::string mark_svg(std::string svg) {
  size_t at = 0;
  if (svg.starts_with("<?xml")) {
    const auto end = svg.find("?>");
    if (end != std::string::npos) at = end + 2;
  }
  svg.insert(at, at ? "\n" + std::string(kSvgComment) : std::string(kSvgComment) + "\n");
  return svg;
}

bool has_mark(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  const std::string h = head(p, 64 * 1024);
  if (h.starts_with(kPngSignature)) return png_marked(h);
  return h.substr(0, 1024).find(kSvgComment) != std::string::npos;
}

std::string describe(const fs::path& p) {
  std::error_code ec;
  const auto st = fs::status(p, ec);
  if (!fs::exists(st)) return "nothing";
  if (fs::is_directory(st)) return "a directory";
  if (!fs::is_regular_file(st)) return "a special file (not a regular file)";
  const std::string size = size_text(p);
  if (size == "0 bytes") return "an empty file";
  const std::string h = head(p, 1024);
  if (h.starts_with(kSqliteHeader)) return fmt::format("a SQLite database ({})", size);
  const char* by = has_mark(p) ? "drawn by placekb" : "not drawn by placekb";
  if (h.starts_with(kPngSignature)) return fmt::format("a PNG image {} ({})", by, size);
  if (h.find("<svg") != std::string::npos) return fmt::format("an SVG image {} ({})", by, size);
  const bool text = std::none_of(h.begin(), h.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 && c != '\n' && c != '\r' && c != '\t';
  });
  return fmt::format("a {}file of {}", text ? "text " : "", size);
}

bool same_file(const fs::path& a, const fs::path& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

bool is_store_file(const fs::path& p, const std::string& store_path) {
  if (store_path.empty()) return false;
  std::vector<std::string> bases{store_path};
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(store_path, ec))) {
    const auto target = fs::canonical(store_path, ec);
    if (!ec) bases.push_back(target.string());
  }
  const std::string name = normal_name(p);
  for (const auto& base : bases)
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      const std::string f = base + suffix;
      // By identity where the file exists; by name too, for a journal not there yet.
      if (same_file(p, f) || name == normal_name(f)) return true;
    }
  return false;
}

std::vector<std::string> check_pictures(const std::vector<PictureTarget>& targets,
                                        const std::string& store_path, bool replace) {
  std::vector<std::string> report;
  for (size_t i = 0; i < targets.size(); ++i) {
    const auto& t = targets[i];
    if (is_store_file(t.path, store_path))
      throw Error(Error::Kind::Conflict,
                  fmt::format("{} {}: that is the store {} (or its journal); a picture never "
                              "overwrites it, --replace or not: choose another file name",
                              t.option, t.path, store_path));
    for (size_t j = 0; j < i; ++j)
      if (same_file(t.path, targets[j].path) || normal_name(t.path) == normal_name(targets[j].path))
        throw Error(Error::Kind::Usage, fmt::format("{} and {} name the same file {}: give each "
                                                    "picture its own file",
                                                    targets[j].option, t.option, t.path));
    std::error_code ec;
    const auto st = fs::status(t.path, ec);
    if (!fs::exists(st)) continue;
    const std::string what = describe(t.path);
    if (!fs::is_regular_file(st))
      throw Error(Error::Kind::Conflict,
                  fmt::format("{} {}: {} is there, not a picture file; choose another file name",
                              t.option, t.path, what));
    if (has_mark(t.path)) {
      report.push_back(fmt::format("replaced {} (a picture placekb drew earlier)", t.path));
    } else if (replace) {
      report.push_back(fmt::format("replaced {} ({}), as --replace asked", t.path, what));
    } else {
      throw Error(Error::Kind::Conflict,
                  fmt::format("{} {}: {} is there, not a picture placekb drew; choose another "
                              "file name, or pass --replace to overwrite it",
                              t.option, t.path, what));
    }
  }
  return report;
}

std::vector<std::string> read_marker(const MarkedDir& d) {
  std::ifstream in(d.dir / d.marker);
  std::vector<std::string> files;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const fs::path p(line);
    if (p.is_absolute() || line.find("..") != std::string::npos) continue;
    files.push_back(line);
  }
  return files;
}

void write_marker(const MarkedDir& d, const std::vector<std::string>& files) {
  const fs::path tmp = d.dir / (d.marker + ".tmp");
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << fmt::format(
               "# placekb {0}: this directory was made by `placekb {0}`, which wrote the files "
               "below and deletes or rewrites only these.",
               d.command)
        << '\n';
    for (const auto& f : files) out << f << '\n';
    out.flush();
    if (!out)
      throw Error(Error::Kind::InvalidInput,
                  fmt::format("{}: cannot write {}", d.command, tmp.string()));
  }
  fs::rename(tmp, d.dir / d.marker);
}

std::vector<std::string> prepare_dir(const MarkedDir& d, bool replace,
                                     const std::function<bool(const fs::path&)>& earlier) {
  std::vector<std::string> report;
  std::error_code ec;
  const auto st = fs::status(d.dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw Error(Error::Kind::Conflict,
                fmt::format("{} {}: {} is there, not a directory; choose a new or empty directory",
                            d.option, d.dir.string(), describe(d.dir)));
  const bool ours = fs::is_regular_file(fs::symlink_status(d.dir / d.marker, ec));
  if (fs::is_directory(st) && !ours) {
    if (earlier && earlier(d.dir)) {
      report.push_back(fmt::format("{}: holds only the files of an earlier {}; rewriting them",
                                   d.dir.string(), d.command));
    } else {
      std::vector<std::string> there;
      for (const auto& e : fs::directory_iterator(d.dir)) {
        there.push_back(e.path().filename().string() + (e.is_directory() ? "/" : ""));
        if (there.size() >= 10000) break;
      }
      std::sort(there.begin(), there.end());
      if (!there.empty() && !replace)
        throw Error(
            Error::Kind::Conflict,
            fmt::format(
                "{} {} was not made by placekb {} (it holds {} entr{}: {}{}); choose a "
                "new or empty {}, or pass --replace to write the {}'s files into it "
                "(files of the same names are replaced, nothing else is deleted)",
                d.option, d.dir.string(), d.command, there.size(), there.size() == 1 ? "y" : "ies",
                fmt::join(there.begin(), there.begin() + std::min<size_t>(4, there.size()), ", "),
                there.size() > 4 ? ", ..." : "", d.option, d.command));
    }
  }
  fs::create_directories(d.dir);
  if (ours) {
    // What an earlier run wrote; the user's own files stay.
    size_t removed = 0;
    for (const auto& f : read_marker(d)) {
      const fs::path p = d.dir / f;
      if (fs::is_regular_file(fs::symlink_status(p, ec)) && fs::remove(p, ec)) ++removed;
    }
    if (removed)
      report.push_back(fmt::format("{}: removed the {} files of the previous {} run",
                                   d.dir.string(), removed, d.command));
  }
  write_marker(d, {});
  return report;
}

std::string note_existing(const MarkedDir& d, const std::vector<std::string>& files) {
  std::vector<std::string> there;
  std::error_code ec;
  for (const auto& f : files)
    if (fs::exists(fs::symlink_status(d.dir / f, ec))) there.push_back(f);
  if (there.empty()) return "";
  return fmt::format(
      "replacing {} existing file{} in {}: {}{}", there.size(), there.size() == 1 ? "" : "s",
      d.dir.string(),
      fmt::join(there.begin(), there.begin() + std::min<size_t>(5, there.size()), ", "),
      there.size() > 5 ? ", ..." : "");
}

}  // namespace placekb::output
