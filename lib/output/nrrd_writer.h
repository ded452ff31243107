// Writes a label map as NRRD (a 3D Slicer .seg.nrrd when the metadata holds
// segment keys): one file, uint16 little-endian samples, gzip-encoded and
// attached to the header; the grid's space ("left-posterior-superior",
// "right-anterior-superior" or "left-anterior-superior" as data.space
// says), space directions (direction x spacing) and space origin written
// to 17 digits, so loadNrrd reads back the same grid; and one
// "key:=value" line per metadata entry (NRRD's \n and \\ escapes applied).
#pragma once
#include <map>
#include <string>

#include "volume/voxel_data.h"

namespace vf {

// Atomic (output_file.h): on any failure no file (complete or partial) is
// left at `path`, and an existing file is replaced only on success. BadInput
// naming the path when a sample is not a whole number in 0..65535, a key is
// empty or holds ":=" or a line break, or the file cannot be written.
void writeLabelNrrd(const VoxelData& data, const std::string& path,
                    const std::map<std::string, std::string>& metadata);

// The NRRD name of a VoxelData::space ("LPS" -> "left-posterior-superior").
std::string nrrdSpaceName(const std::string& space);

}  // namespace vf
