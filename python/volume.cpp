// volumeflies.Volume: a scan held in memory, from a numpy array (nibabel,
// pydicom, SimpleITK) or from any file the CLI reads; scenes take it in
// place of a [volume] file.
#include <climits>
#include <cmath>
#include <cstring>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "core/error.h"
#include "volume/loaders/dicom.h"
#include "volume/loaders/loaders.h"

namespace vf::python {

namespace {

// Which array index each volume axis is: axes = "xyz" (array[x, y, z],
// nibabel's order), "zyx" (array[z, y, x], SimpleITK's and a stack of
// pydicom slices), or any other order of the three letters.
std::array<int, 3> axisOrder(const std::string& axes) {
  std::array<int, 3> at{-1, -1, -1};
  if (axes.size() == 3)
    for (int i = 0; i < 3; ++i) {
      const char c = axes[size_t(i)];
      if (c >= 'x' && c <= 'z' && at[size_t(c - 'x')] < 0) at[size_t(c - 'x')] = i;
    }
  for (int a : at)
    if (a < 0) badInput("axes: \"" + axes + "\" must name x, y and z once each, e.g. \"xyz\" (array[x, y, z]) or \"zyx\"");
  return at;
}

bool scalarTypeOf(const py::dtype& dt, ScalarType& out) {
  const char kind = dt.kind();
  const size_t n = size_t(dt.itemsize());
  const ScalarType u[] = {ScalarType::UInt8, ScalarType::UInt16, ScalarType::UInt32, ScalarType::UInt64};
  const ScalarType s[] = {ScalarType::Int8, ScalarType::Int16, ScalarType::Int32, ScalarType::Int64};
  const int k = n == 1 ? 0 : n == 2 ? 1 : n == 4 ? 2 : n == 8 ? 3 : -1;
  if (k < 0) return false;
  if (kind == 'u') out = u[k];
  else if (kind == 'i') out = s[k];
  else if (kind == 'f' && k >= 2) out = k == 2 ? ScalarType::Float32 : ScalarType::Float64;
  else return false;
  return true;
}

// The array's samples as floats, x fastest, whatever its memory order.
template <typename T>
void copySamples(const char* base, const std::array<ssize_t, 3>& stride, const std::array<size_t, 3>& dims,
                 float* out) {
  for (size_t z = 0; z < dims[2]; ++z)
    for (size_t y = 0; y < dims[1]; ++y) {
      const char* row = base + ssize_t(z) * stride[2] + ssize_t(y) * stride[1];
      for (size_t x = 0; x < dims[0]; ++x) {
        T v;
        std::memcpy(&v, row + ssize_t(x) * stride[0], sizeof(T));
        *out++ = float(v);
      }
    }
}

openvdb::math::Vec3d vec3(const py::object& o, const char* what, openvdb::math::Vec3d fallback) {
  if (o.is_none()) return fallback;
  std::vector<double> v;
  try {
    v = o.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    badInput(std::string(what) + ": expected three numbers");
  }
  if (v.size() != 3) badInput(std::string(what) + ": expected three numbers, got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) badInput(std::string(what) + ": values must be finite");
  return {v[0], v[1], v[2]};
}

py::array_t<double> matrix(const py::object& o, const char* what, int rows, int cols) {
  auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!m || m.ndim() != 2 || m.shape(0) != rows || m.shape(1) != cols)
    badInput(std::string(what) + ": expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
  return m;
}

// Array-likes (nested lists, nibabel's img.dataobj, anything numpy.asarray
// takes) as numpy makes them; anything else is a TypeError naming its type.
py::array arrayOf(const py::object& o, const std::string& name) {
  if (py::isinstance<py::array>(o)) return py::reinterpret_borrow<py::array>(o);
  auto refuse = [&] {
    wrongType("Volume.from_numpy", "a 3-D numpy array or an array-like (e.g. nibabel's img.dataobj)", o);
  };
  if (py::isinstance<py::str>(o) || py::isinstance<py::bytes>(o) || py::isinstance<py::dict>(o)) refuse();
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asanyarray")(o);
  } catch (py::error_already_set& e) {
    // Ragged nesting; a proxy's read error or a MemoryError stays as raised.
    if (!e.matches(PyExc_ValueError) || !(py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o))) throw;
    std::string why = py::str(e.value()).cast<std::string>();
    why = why.substr(0, why.find('\n'));
    badInput(name + ": the " + typeName(o) + " is not a regular array (" + why + ")");
  }
  const py::array array = py::reinterpret_borrow<py::array>(a);
  // A scalar, a set, a list of strings: numpy wraps them, but they hold no samples.
  const char kind = array.dtype().kind();
  if (array.ndim() == 0 || kind == 'O' || kind == 'U' || kind == 'S' || kind == 'V') refuse();
  return array;
}

PyVolume fromNumpy(const py::args& args, const py::kwargs& kwargs) {
  const std::vector<py::object> a = callArguments(
      "Volume.from_numpy", args, kwargs,
      {"array", "spacing", "origin", "direction", "frame", "axes", "affine", "name"}, 5, 1);
  const py::object &spacing = a[1], &origin = a[2], &direction = a[3], &affine = a[6];
  const std::string name = a[7].is_none() ? "numpy array" : textArg(a[7], "name");
  const std::string axes = a[5].is_none() ? "xyz" : textArg(a[5], "axes");
  // An affine is nibabel's img.affine, which is RAS whatever the file: the
  // LPS default would turn the head 180 degrees about its long axis.
  const std::string frame = !a[4].is_none() ? textArg(a[4], "frame") : affine.is_none() ? "LPS" : "RAS";
  py::array array = arrayOf(a[0], name);
  if (array.ndim() != 3) {
    std::string shape;
    for (ssize_t i = 0; i < array.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(array.shape(i));
    size_t ones = 0;
    for (ssize_t i = 0; i < array.ndim(); ++i) ones += array.shape(i) == 1;
    badInput(name + ": expected a 3-D array, got shape (" + shape + ")" +
             (array.ndim() > 3 && array.ndim() - ssize_t(ones) <= 3 ? "; array.squeeze() drops the axes of length 1" : ""));
  }
  VoxelData v;
  v.source = name;
  if (!scalarTypeOf(array.dtype(), v.type))
    badInput(name + ": dtype " + py::str(array.dtype()).cast<std::string>() +
             " is not one the loaders take (uint8..uint64, int8..int64, float32, float64)" +
             (array.dtype().kind() == 'b' ? "; for a mask use array.astype(numpy.uint8)" : ""));
  if (!array.dtype().attr("isnative").cast<bool>())
    array = array.attr("astype")(array.dtype().attr("newbyteorder")("="));
  if (frame != "LPS" && frame != "RAS" && frame != "LAS")
    badInput(name + ": frame \"" + frame + "\" must be \"LPS\" (DICOM, ITK), \"RAS\" (NIfTI, nibabel) or \"LAS\"");
  v.space = frame;
  const std::array<int, 3> at = axisOrder(axes);
  std::array<ssize_t, 3> stride{};
  std::array<uint64_t, 3> dims64{};
  for (int a = 0; a < 3; ++a) {
    v.dims[size_t(a)] = size_t(array.shape(at[size_t(a)]));
    dims64[size_t(a)] = v.dims[size_t(a)];
    stride[size_t(a)] = array.strides(at[size_t(a)]);
  }
  checkDimensions(name, dims64);
  openvdb::math::Mat3d columns = openvdb::math::Mat3d::identity();
  if (!affine.is_none()) {
    if (!spacing.is_none() || !origin.is_none() || !direction.is_none())
      badInput(name + ": give either affine or spacing, origin and direction, not both");
    const auto m = matrix(affine, "affine", 4, 4);
    const auto r = m.unchecked<2>();
    for (int i = 0; i < 3; ++i) {
      v.origin[i] = r(i, 3);
      for (int j = 0; j < 3; ++j) columns[i][j] = r(i, j);
    }
    v.spacing = {1.0, 1.0, 1.0};
  } else {
    v.spacing = vec3(spacing, "spacing", {1.0, 1.0, 1.0});
    v.origin = vec3(origin, "origin", {0.0, 0.0, 0.0});
    if (!direction.is_none()) {
      const auto r = matrix(direction, "direction", 3, 3).unchecked<2>();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) columns[i][j] = r(i, j);
    }
  }
  for (int i = 0; i < 3; ++i)
    if (!(v.spacing[i] > 0.0)) badInput(name + ": spacing must be positive along every axis");
  const std::string problem = applyDirectionColumns(v, columns);
  if (!problem.empty()) badInput(name + ": " + (affine.is_none() ? "direction " : "affine ") + problem);
  v.values.resize(v.voxelCount());
  {
    const char* base = static_cast<const char*>(array.data());
    float* out = v.values.data();
    py::gil_scoped_release nogil;
    switch (v.type) {
      case ScalarType::UInt8: copySamples<uint8_t>(base, stride, v.dims, out); break;
      case ScalarType::Int8: copySamples<int8_t>(base, stride, v.dims, out); break;
      case ScalarType::UInt16: copySamples<uint16_t>(base, stride, v.dims, out); break;
      case ScalarType::Int16: copySamples<int16_t>(base, stride, v.dims, out); break;
      case ScalarType::UInt32: copySamples<uint32_t>(base, stride, v.dims, out); break;
      case ScalarType::Int32: copySamples<int32_t>(base, stride, v.dims, out); break;
      case ScalarType::UInt64: copySamples<uint64_t>(base, stride, v.dims, out); break;
      case ScalarType::Int64: copySamples<int64_t>(base, stride, v.dims, out); break;
      case ScalarType::Float32: copySamples<float>(base, stride, v.dims, out); break;
      case ScalarType::Float64: copySamples<double>(base, stride, v.dims, out); break;
    }
  }
  finaliseRanges(v);
  return PyVolume{std::make_shared<const VoxelData>(std::move(v))};
}

PyVolume load(const py::object& pathArgument, const py::object& series, const py::object& grid,
              const py::object& layer, const py::object& allowOutsideData, const py::object& maxMemory) {
  const std::string path = pathArg(pathArgument, "path");
  LoadOptions o;
  if (isInteger(series)) o.series = std::to_string(integerArg(series, "series"));
  else if (!series.is_none()) o.series = textArg(series, "series");
  if (!grid.is_none()) o.grid = textArg(grid, "grid");
  if (!layer.is_none()) {
    const long long l = integerArg(layer, "layer");
    if (l < INT_MIN || l > INT_MAX) badInput("layer: " + std::to_string(l) + " is not a layer index");
    o.layer = int(l);
  }
  o.allowOutsideData = flagArg(allowOutsideData, "allow_outside_data");
  o.limits = limitsFrom(maxMemory, py::none());
  Session session(o.limits);
  VoxelData v;
  runReleased(session, [&] { v = loadVoxelData(path, o); });
  return PyVolume{std::make_shared<const VoxelData>(std::move(v))};
}

// A DICOM folder's series, in the order `series=` indexes them (from 1).
py::list dicomSeries(const py::object& pathArgument, const py::object& maxMemory) {
  const std::string path = pathArg(pathArgument, "path");
  const ResourceLimits limits = limitsFrom(maxMemory, py::none());
  Session session(limits);
  DicomListing listing;
  runReleased(session, [&] {
    if (!isDicomInput(path)) badInput(path, "is not a DICOM folder or file");
    listing = listDicomSeries(path, limits);
  });
  py::list out;
  size_t index = 0;
  for (const DicomSeries& s : listing.series) {
    py::dict d;
    d["index"] = ++index;
    d["uid"] = s.uid;
    d["modality"] = s.modality;
    d["description"] = s.description;
    d["number"] = s.number;
    d["files"] = s.files;
    d["shape"] = py::make_tuple(s.dims[0], s.dims[1], s.dims[2]);
    d["volume"] = s.volume;
    d["note"] = s.note;
    out.append(d);
  }
  return out;
}

py::array_t<float> toNumpy(const PyVolume& vol, const py::object& axes) {
  const VoxelData& v = *vol.data;
  const std::array<int, 3> at = axisOrder(textArg(axes, "axes"));
  std::vector<ssize_t> shape(3), strides(3);
  const ssize_t step[3] = {4, ssize_t(4 * v.dims[0]), ssize_t(4 * v.dims[0] * v.dims[1])};
  for (int a = 0; a < 3; ++a) {
    shape[size_t(at[size_t(a)])] = ssize_t(v.dims[size_t(a)]);
    strides[size_t(at[size_t(a)])] = step[a];
  }
  auto* copy = new std::vector<float>(v.values);
  py::capsule owner(copy, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>(shape, strides, copy->data(), owner);
}

py::tuple triple(const openvdb::math::Vec3d& x) { return py::make_tuple(x[0], x[1], x[2]); }

// from_numpy takes (*args, **kwargs), so that no call prints its array
// (callArguments), and says its signature here.
constexpr const char* kFromNumpyDoc =
    "from_numpy(array, spacing=None, origin=None, direction=None, frame=None, *, axes=\"xyz\", affine=None, "
    "name=\"numpy array\") -> Volume\n\n"
    "A volume from a 3-D numpy array, or anything numpy.asarray takes (a nested list, nibabel's img.dataobj), "
    "of any integer type, float32 or float64, in C or Fortran order. axes says which array index is x, y and "
    "z: \"xyz\" (array[x, y, z], as nibabel gives) or \"zyx\" (array[z, y, x], as SimpleITK and stacked "
    "pydicom slices give). spacing (mm per voxel along x, y, z), origin (the world position of voxel 0, 0, 0) "
    "and direction (3x3, column i the world direction of axis i) are in the world frame `frame`: \"LPS\" "
    "(DICOM, ITK) or \"RAS\" (NIfTI, nibabel). affine (4x4, nibabel's img.affine) replaces all three. frame "
    "None means \"RAS\" with an affine (nibabel's is always RAS) and \"LPS\" without. Integer data normalise "
    "over their type's range, floating data over their own, as files do. The samples are copied.";

}  // namespace

void bindVolume(py::module_& m) {
  py::class_<PyVolume> volume(m, "Volume",
                              "A scan in memory: samples on a grid with its spacing, origin, axis directions and "
                              "world frame. Make one with Volume.from_numpy or volumeflies.load; pass it to "
                              "Scene(volumes=...).");
  {
    // The signature is the docstring's first line: pybind's would read (*args, **kwargs).
    py::options signatures;
    signatures.disable_function_signatures();
    volume.def_static("from_numpy", &fromNumpy, kFromNumpyDoc);
  }
  volume.def("to_numpy", &toNumpy, py::arg("axes") = "xyz", "The samples as float32, indexed as `axes` says.")
      .def_property_readonly("shape", [](const PyVolume& v) {
        return py::make_tuple(v.data->dims[0], v.data->dims[1], v.data->dims[2]);
      }, "Samples along x, y, z.")
      .def_property_readonly("spacing", [](const PyVolume& v) { return triple(v.data->spacing); })
      .def_property_readonly("origin", [](const PyVolume& v) { return triple(v.data->origin); })
      .def_property_readonly("direction", [](const PyVolume& v) {
        py::array_t<double> d({3, 3});
        auto w = d.mutable_unchecked<2>();
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) w(i, j) = v.data->direction[i][j];
        return d;
      }, "3x3; column i is the unit world direction of axis i.")
      .def_property_readonly("frame", [](const PyVolume& v) { return v.data->space; })
      .def_property_readonly("dtype", [](const PyVolume& v) { return std::string(scalarName(v.data->type)); })
      .def_property_readonly("range", [](const PyVolume& v) {
        return py::make_tuple(v.data->formatRange[0], v.data->formatRange[1]);
      }, "The range iso-values given as percentages or normalised refer to.")
      .def_property_readonly("source", [](const PyVolume& v) { return v.data->source; })
      .def("__repr__", [](const PyVolume& v) {
        const VoxelData& d = *v.data;
        return "<volumeflies.Volume " + d.source + ": " + std::to_string(d.dims[0]) + "x" +
               std::to_string(d.dims[1]) + "x" + std::to_string(d.dims[2]) + " " + scalarName(d.type) + ", " +
               d.space + ">";
      });
  m.def("load", &load, py::arg("path"), py::kw_only(), py::arg("series") = py::none(), py::arg("grid") = py::none(),
        py::arg("layer") = py::none(), py::arg("allow_outside_data") = false, py::arg("max_memory") = py::none(),
        "A volume from any file the command line reads (.vdb .nrrd .nhdr .seg.nrrd .mha .mhd .vti .nii "
        ".nii.gz .desc, or a DICOM folder; series picks one of several by UID or 1-based index).");
  m.def("dicom_series", &dicomSeries, py::arg("path"), py::kw_only(), py::arg("max_memory") = py::none(),
        "The series of a DICOM folder, as `volumeflies info` lists them: dicts of index (what load's series= "
        "takes), uid, modality, description, number, files, shape (columns, rows, slices), volume (loadable "
        "as a volume) and note (why not).");
}

}  // namespace vf::python
