// The bytes of a .vti DataArray: base64 (inline "binary" arrays and
// base64-encoded appended data, in one or several padded streams), the
// binary layout's size header, and vtkZLibDataCompressor's block header and
// blocks; ascii arrays go to parseAsciiSamples. Every size a header states is
// checked against the bytes that are there before it is trusted.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "volume/loaders/vti_internal.h"

namespace vf::vti {

namespace {

// ---- base64 ----------------------------------------------------------------

// Decodes base64, skipping whitespace. A '=' pad ends one encoded stream and
// a new one may follow: VTK encodes a compressed array's header and its
// blocks as two separately padded streams, while other writers use one.
// With stopAtForeign (appended base64), decoding ends at the first
// character that is not base64 instead of failing.
std::vector<uint8_t> decodeBase64(const Context& c, const pugi::xml_node& n, const char* s,
                                  size_t size, bool stopAtForeign) {
  static const auto table = [] {
    std::array<int8_t, 256> t{};
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<uint8_t>(alphabet[i])] = static_cast<int8_t>(i);
    for (char ws : {' ', '\t', '\n', '\r', '\f', '\v'}) t[static_cast<uint8_t>(ws)] = -2;
    t[static_cast<uint8_t>('=')] = -3;
    return t;
  }();
  std::vector<uint8_t> out;
  out.reserve(size / 4 * 3 + 3);
  uint32_t acc = 0;
  int have = 0;      // sextets in the current quantum
  int padsLeft = 0;  // '=' still expected after "xx="
  for (size_t i = 0; i < size; ++i) {
    const int v = table[static_cast<uint8_t>(s[i])];
    if (v >= 0) {
      padsLeft = 0;
      acc = (acc << 6) | static_cast<uint32_t>(v);
      if (++have == 4) {
        out.push_back(static_cast<uint8_t>(acc >> 16));
        out.push_back(static_cast<uint8_t>(acc >> 8));
        out.push_back(static_cast<uint8_t>(acc));
        have = 0;
        acc = 0;
      }
    } else if (v == -2) {
      continue;
    } else if (v == -3) {
      if (have == 2) {
        out.push_back(static_cast<uint8_t>(acc >> 4));
        padsLeft = 1;
      } else if (have == 3) {
        out.push_back(static_cast<uint8_t>(acc >> 10));
        out.push_back(static_cast<uint8_t>(acc >> 2));
      } else if (have == 0 && padsLeft > 0) {
        --padsLeft;
      } else {
        bad(c, n, "invalid base64: misplaced '=' at character " + std::to_string(i));
      }
      have = 0;
      acc = 0;
    } else if (stopAtForeign) {
      break;
    } else {
      const unsigned char ch = static_cast<unsigned char>(s[i]);
      bad(c, n,
          "invalid base64 character " +
              (std::isprint(ch) ? quoteText(std::string(1, static_cast<char>(ch)))
                                : "code " + std::to_string(ch)) +
              " at character " + std::to_string(i) + " of the data");
    }
  }
  // Tolerate missing final padding, but one lone sextet cannot be a byte.
  if (have == 1) bad(c, n, "invalid base64: the data ends in the middle of a byte");
  if (have == 2) out.push_back(static_cast<uint8_t>(acc >> 4));
  if (have == 3) {
    out.push_back(static_cast<uint8_t>(acc >> 10));
    out.push_back(static_cast<uint8_t>(acc >> 2));
  }
  return out;
}

// ---- binary array layout ---------------------------------------------------

uint64_t headerWord(const Context& c, const uint8_t* p) {
  uint64_t v = 0;
  const int n = c.header64 ? 8 : 4;
  for (int i = 0; i < n; ++i) {
    const int shift = 8 * (c.endian == Endian::Little ? i : n - 1 - i);
    v |= static_cast<uint64_t>(p[i]) << shift;
  }
  return v;
}

std::string bytesText(uint64_t n) { return std::to_string(n) + " bytes"; }

// Uncompressed layout: [nbytes] then the bytes.
const uint8_t* unpackPlain(const Context& c, const pugi::xml_node& n, const uint8_t* p,
                           size_t avail, uint64_t need) {
  const size_t ws = c.header64 ? 8 : 4;
  if (avail < ws) bad(c, n, "data truncated: the file ends inside the array's header");
  const uint64_t size = headerWord(c, p);
  if (size != need)
    bad(c, n,
        "header says the array holds " + bytesText(size) + " but its Extent and type need " +
            bytesText(need));
  if (size > avail - ws)
    bad(c, n,
        "data truncated: the array needs " + bytesText(size) + " but only " +
            bytesText(avail - ws) + " remain in the file");
  return p + ws;
}

// Compressed layout: [nblocks, blocksize, lastblocksize, compsize_1..n] then
// the zlib blocks back to back; lastblocksize 0 means the last block is full.
struct Blocks {
  uint64_t blockSize = 0, last = 0;
  std::vector<uint64_t> sizes;     // compressed size of each block
  const uint8_t* first = nullptr;  // first compressed block
};

Blocks readBlockHeader(const Context& c, const pugi::xml_node& n, const uint8_t* p, size_t avail,
                       uint64_t need) {
  const size_t ws = c.header64 ? 8 : 4;
  if (avail < 3 * ws) bad(c, n, "data truncated: the file ends inside the compression header");
  Blocks h;
  const uint64_t blocks = headerWord(c, p);
  h.blockSize = headerWord(c, p + ws);
  const uint64_t lastField = headerWord(c, p + 2 * ws);
  if (blocks > (avail - 3 * ws) / ws)
    bad(c, n,
        "compression header lists " + std::to_string(blocks) +
            " blocks, more than the file has room for (truncated or corrupt header)");
  h.last = lastField ? lastField : h.blockSize;
  if (h.last > h.blockSize)
    bad(c, n,
        "compression header's last block (" + bytesText(h.last) +
            ") is larger than its block size (" + bytesText(h.blockSize) + ")");
  const bool fits = blocks == 0 || (h.blockSize > 0 && blocks - 1 <= need / h.blockSize);
  const uint64_t total = blocks == 0 ? 0 : fits ? (blocks - 1) * h.blockSize + h.last : 0;
  if (!fits || total != need)
    bad(c, n,
        "compressed blocks (" + std::to_string(blocks) + " x " + bytesText(h.blockSize) +
            ", last " + bytesText(h.last) + ": " +
            (fits ? bytesText(total) : std::string("far too many bytes")) +
            ") do not add up to the " + bytesText(need) + " its Extent and type need");
  const size_t headerBytes = (3 + static_cast<size_t>(blocks)) * ws;
  h.sizes.resize(static_cast<size_t>(blocks));
  uint64_t sum = 0;
  for (size_t b = 0; b < h.sizes.size(); ++b) {
    h.sizes[b] = headerWord(c, p + (3 + b) * ws);
    sum += std::min<uint64_t>(h.sizes[b], avail);  // clamped so the sum cannot overflow
  }
  if (sum > avail - headerBytes)
    bad(c, n,
        "data truncated: compressed block sizes add up to " + bytesText(sum) + " but only " +
            bytesText(avail - headerBytes) + " remain in the file");
  h.first = p + headerBytes;
  return h;
}

std::vector<uint8_t> inflateBlock(const Context& c, const pugi::xml_node& n, const Blocks& h,
                                  size_t b, const uint8_t* src) {
  const size_t expect = static_cast<size_t>(b + 1 == h.sizes.size() ? h.last : h.blockSize);
  const size_t size = static_cast<size_t>(h.sizes[b]);
  const std::string which =
      "block " + std::to_string(b + 1) + " of " + std::to_string(h.sizes.size());
  try {
    return inflateStream(c.path, src, size, expect, false);
  } catch (const Error& e) {
    throw Error(e.kind(), std::string(e.what()) + " (" + which + " in " + where(c, n) + ")");
  }
}

// Blocks are decoded straight into floats when they hold whole samples (as
// VTK's always do); otherwise they are joined first.
void decodeZlib(const Context& c, const pugi::xml_node& n, ScalarType type, const uint8_t* p,
                size_t avail, size_t count, float* out) {
  const size_t es = scalarSize(type);
  const Blocks h = readBlockHeader(c, n, p, avail, static_cast<uint64_t>(count) * es);
  const bool whole = h.blockSize % es == 0;
  std::vector<uint8_t> joined(whole ? 0 : count * es);
  const uint8_t* src = h.first;
  for (size_t b = 0; b < h.sizes.size(); ++b) {
    const std::vector<uint8_t> block = inflateBlock(c, n, h, b, src);
    const size_t at = b * static_cast<size_t>(h.blockSize);
    if (whole)
      decodeSamples(block.data(), block.size() / es, type, c.endian, out + at / es);
    else
      std::memcpy(joined.data() + at, block.data(), block.size());
    src += h.sizes[b];
  }
  if (!whole) decodeSamples(joined.data(), count, type, c.endian, out);
}

// Decodes one binary-layout array (header + payload at p) into floats.
void decodeBinary(const Context& c, const pugi::xml_node& n, ScalarType type, const uint8_t* p,
                  size_t avail, size_t count, float* out) {
  if (c.zlib) return decodeZlib(c, n, type, p, avail, count, out);
  const uint64_t need = static_cast<uint64_t>(count) * scalarSize(type);
  decodeSamples(unpackPlain(c, n, p, avail, need), count, type, c.endian, out);
}

void decodeAscii(const Context& c, const pugi::xml_node& n, size_t count, float* out) {
  const std::string problem = parseAsciiSamples(n.child_value(), count, out, "its Extent");
  if (!problem.empty()) bad(c, n, problem);
}

void decodeAppended(const Context& c, const pugi::xml_node& n, ScalarType type, size_t count,
                    float* out) {
  if (!c.hasAppended) bad(c, n, "format is appended but the file has no <AppendedData>");
  if (!c.blob) badInput(c.path, "<AppendedData> has no '_' marker before its data");
  if (!n.attribute("offset")) bad(c, n, "format is appended but the offset attribute is missing");
  const int64_t offset = integerOf(c, n, "offset", n.attribute("offset").as_string());
  if (offset < 0 || static_cast<uint64_t>(offset) >= c.blobSize)
    bad(c, n,
        "offset " + std::to_string(offset) + " is past the end of the appended data (" +
            bytesText(c.blobSize) + ")");
  const uint8_t* p = c.blob + offset;
  const size_t avail = c.blobSize - static_cast<size_t>(offset);
  if (!c.appendedBase64) return decodeBinary(c, n, type, p, avail, count, out);
  const std::vector<uint8_t> bytes =
      decodeBase64(c, n, reinterpret_cast<const char*>(p), avail, true);
  decodeBinary(c, n, type, bytes.data(), bytes.size(), count, out);
}

}  // namespace

void decodeArray(const Context& c, const pugi::xml_node& n, ScalarType type, size_t count,
                 float* out) {
  const std::string format = n.attribute("format").as_string();
  if (format == "appended") return decodeAppended(c, n, type, count, out);
  if (format == "binary") {
    const char* text = n.child_value();
    const std::vector<uint8_t> bytes = decodeBase64(c, n, text, std::strlen(text), false);
    return decodeBinary(c, n, type, bytes.data(), bytes.size(), count, out);
  }
  if (format == "ascii") return decodeAscii(c, n, count, out);
  bad(c, n, "format must be appended, binary or ascii, got " + quoteText(format));
}

// The file must hold an array before anything is allocated for it: a small
// file whose Extent claims gigabytes fails here, not in the allocator.
// Arrays below 64 MiB (as floats) are left to the decoders, whose messages
// say more precisely what is wrong.
void checkArrayFits(const Context& c, const pugi::xml_node& n, ScalarType type, size_t count) {
  if (count < (size_t(16) << 20)) return;
  const std::string format = n.attribute("format").as_string();
  const uint64_t bytes = static_cast<uint64_t>(count) * scalarSize(type);
  const uint64_t packed = c.zlib ? minStoredBytes(Storage::Deflate, bytes) : bytes;
  uint64_t minimum = 0, available = 0;
  if (format == "appended") {
    minimum = c.appendedBase64 ? minStoredBytes(Storage::Base64, packed) : packed;
    available = c.blobSize;
  } else if (format == "binary") {
    minimum = minStoredBytes(Storage::Base64, packed);
    available = std::strlen(n.child_value());
  } else if (format == "ascii") {
    minimum = minAsciiBytes(count);
    available = std::strlen(n.child_value());
  } else {
    return;  // decodeArray names the bad format
  }
  checkStoredSize(c.path, available, minimum,
                  where(c, n) + " (" + std::to_string(count) + " x " + scalarName(type) + ", " +
                      format + (c.zlib ? ", zlib" : "") + ")");
}

}  // namespace vf::vti
