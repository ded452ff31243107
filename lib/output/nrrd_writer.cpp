// NRRD label-map writer; see nrrd_writer.h. The samples are converted to
// uint16 and deflated in chunks, so writing needs no second copy of the
// volume. The gzip header zlib writes has no name and mtime 0: the same label
// map always gives the same bytes.
#include "output/nrrd_writer.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "core/error.h"
#include "output/output_file.h"

namespace vf {

namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vectorText(double x, double y, double z) {
  return "(" + number(x) + "," + number(y) + "," + number(z) + ")";
}

// NRRD escapes in keys and values: backslash and newline.
std::string escapeKeyValue(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

void checkKey(const std::string& path, const std::string& key) {
  if (key.empty()) badInput(path, "NRRD metadata key is empty");
  if (key.find(":=") != std::string::npos || key.find('\r') != std::string::npos)
    badInput(path, "NRRD metadata key \"" + key + "\" holds \":=\" or a line break");
}

void checkSamples(const VoxelData& data, const std::string& path) {
  if (data.values.size() != data.voxelCount() || data.voxelCount() == 0)
    internalError(path + ": writeLabelNrrd given " + std::to_string(data.values.size()) + " values for " +
                  std::to_string(data.dims[0]) + " x " + std::to_string(data.dims[1]) + " x " +
                  std::to_string(data.dims[2]) + " voxels");
  for (size_t i = 0; i < data.values.size(); ++i) {
    const float v = data.values[i];
    if (!(v >= 0.0f && v <= 65535.0f) || v != std::floor(v))
      badInput(path, "not a uint16 label map: sample " + number(v) + " at voxel " + std::to_string(i) +
                         " is not a whole number in 0..65535");
  }
}

std::string header(const VoxelData& d, const std::map<std::string, std::string>& metadata) {
  std::string h = "NRRD0004\n";
  h += "# Complete NRRD file format specification at:\n";
  h += "# http://teem.sourceforge.net/nrrd/format.html\n";
  h += "type: unsigned short\n";
  h += "dimension: 3\n";
  h += "space: " + nrrdSpaceName(d.space) + "\n";
  h += "sizes: " + std::to_string(d.dims[0]) + " " + std::to_string(d.dims[1]) + " " + std::to_string(d.dims[2]) + "\n";
  h += "space directions:";
  for (int i = 0; i < 3; ++i) {
    const openvdb::math::Vec3d c = d.direction.col(i) * d.spacing[i];
    h += " " + vectorText(c[0], c[1], c[2]);
  }
  h += "\n";
  h += "kinds: domain domain domain\n";
  h += "endian: little\n";
  h += "encoding: gzip\n";
  h += "space origin: " + vectorText(d.origin[0], d.origin[1], d.origin[2]) + "\n";
  for (const auto& [key, value] : metadata) h += escapeKeyValue(key) + ":=" + escapeKeyValue(value) + "\n";
  return h + "\n";
}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

void writeAll(FILE* f, const void* bytes, size_t size, const std::string& path) {
  if (size && std::fwrite(bytes, 1, size, f) != size)
    badInput(path, std::string("write failed: ") + std::strerror(errno));
}

// Deflates the samples as uint16 little-endian into a gzip stream.
void writeSamples(FILE* f, const VoxelData& d, const std::string& path) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    internalError(path + ": zlib deflateInit2 failed");
  std::unique_ptr<z_stream, int (*)(z_stream*)> guard(&z, deflateEnd);
  constexpr size_t kChunk = 1 << 16;  // samples per step
  std::vector<uint8_t> in(2 * kChunk), out(1 << 17);
  const size_t n = d.values.size();
  for (size_t at = 0;;) {
    const size_t take = std::min(kChunk, n - at);
    for (size_t k = 0; k < take; ++k) {
      const uint16_t v = static_cast<uint16_t>(d.values[at + k]);
      in[2 * k] = uint8_t(v & 0xff);
      in[2 * k + 1] = uint8_t(v >> 8);
    }
    at += take;
    const int flush = at == n ? Z_FINISH : Z_NO_FLUSH;
    z.next_in = in.data();
    z.avail_in = uInt(2 * take);
    int rc = Z_OK;
    do {
      z.next_out = out.data();
      z.avail_out = uInt(out.size());
      rc = deflate(&z, flush);
      if (rc == Z_STREAM_ERROR) internalError(path + ": zlib deflate failed");
      writeAll(f, out.data(), out.size() - z.avail_out, path);
    } while (z.avail_out == 0);
    if (flush == Z_FINISH) {
      if (rc != Z_STREAM_END) internalError(path + ": zlib deflate did not finish");
      return;
    }
  }
}

}  // namespace

std::string nrrdSpaceName(const std::string& space) {
  if (space == "RAS") return "right-anterior-superior";
  if (space == "LAS") return "left-anterior-superior";
  return "left-posterior-superior";
}

void writeLabelNrrd(const VoxelData& data, const std::string& path,
                    const std::map<std::string, std::string>& metadata) {
  for (const auto& kv : metadata) checkKey(path, kv.first);
  checkSamples(data, path);
  const std::string text = header(data, metadata);
  writeOutputFile(path, [&](const std::string& temp) {
    std::unique_ptr<FILE, FileCloser> f(std::fopen(temp.c_str(), "wb"));
    if (!f) badInput(path, std::string("cannot create output: ") + std::strerror(errno));
    writeAll(f.get(), text.data(), text.size(), path);
    writeSamples(f.get(), data, path);
    FILE* raw = f.release();
    if (std::fclose(raw) != 0) badInput(path, std::string("write failed: ") + std::strerror(errno));
  });
}

}  // namespace vf
