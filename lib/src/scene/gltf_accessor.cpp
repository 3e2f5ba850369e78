// panorelight — glTF accessors: validation before any allocation, then reading.
//
// An accessor is checked against its rule (type, componentType, normalized), its bufferView
// (byteStride, byteOffset + (count-1)*stride + element size within the view) and the view
// against its buffer; sparse accessors are supported (indices strictly inside [0, count),
// values and indices views checked alike). An accessor with no bufferView reads as zeros
// (then sparse values); its count may not exceed the scene's total buffer bytes. Normalized
// integers map as in the glTF spec: unsigned c/(2^n-1), signed max(c/(2^(n-1)-1), -1).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "gltf_internal.hpp"
#include "panorelight/core/error.hpp"

namespace pano::gltf {
namespace {

const char* type_name(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "unknown";
  }
}

const char* component_name(int c) {
  switch (c) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return "DOUBLE";
    default:
      return "unknown";
  }
}

int component_size(int c) {
  switch (c) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // DOUBLE is not a valid glTF 2.0 accessor component type
  }
}

int component_count(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

// Checks that `count` elements of `elem` bytes at `offset` with `stride` fit bufferView `bv`;
// returns the view's stride.
uint64_t check_range(const tinygltf::Model& m, const std::string& file, const std::string& what,
                     int bv, uint64_t offset, uint64_t count, uint64_t elem, uint64_t comp,
                     bool allow_stride) {
  if (bv < 0 || size_t(bv) >= m.bufferViews.size())
    throw_input(file, "{}: bufferView {} out of range ({} bufferViews)", what, bv,
                m.bufferViews.size());
  const auto& view = m.bufferViews[size_t(bv)];
  if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size())
    throw_input(file, "bufferView {}: buffer {} out of range ({} buffers)", bv, view.buffer,
                m.buffers.size());
  uint64_t blen = m.buffers[size_t(view.buffer)].data.size();
  if (view.byteOffset > blen || view.byteLength > blen - view.byteOffset)
    throw_input(file, "bufferView {}: byteOffset {} + byteLength {} exceeds buffer {} ({} bytes)",
                bv, view.byteOffset, view.byteLength, view.buffer, blen);
  uint64_t stride = elem;
  if (view.byteStride != 0) {
    if (!allow_stride)
      throw_input(file, "{}: bufferView {} has a byteStride, not allowed here", what, bv);
    stride = view.byteStride;
    if (stride < elem || stride % comp != 0 || stride > 252)
      throw_input(file, "{}: bufferView {} byteStride {} invalid for {}-byte elements", what, bv,
                  stride, elem);
  }
  if (offset % comp != 0)
    throw_input(file, "{}: byteOffset {} not a multiple of the component size {}", what, offset,
                comp);
  uint64_t len = view.byteLength;
  if (offset > len || len - offset < elem)
    throw_input(file,
                "{}: byteOffset {} leaves no room for one element in bufferView {} ({} bytes)",
                what, offset, bv, len);
  uint64_t max_count = (len - offset - elem) / stride + 1;
  if (count > max_count)
    throw_input(file, "{}: count {} exceeds bufferView {} (max {})", what, count, bv, max_count);
  return stride;
}

// Pointer to element `i` component bytes (validated).
const unsigned char* element_ptr(const tinygltf::Model& m, int bv, uint64_t offset, uint64_t stride,
                                 uint64_t i) {
  const auto& view = m.bufferViews[size_t(bv)];
  return m.buffers[size_t(view.buffer)].data.data() + view.byteOffset + offset + i * stride;
}

float read_component(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? float(*p) / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return float(v);
    }
    default:
      return 0.0f;
  }
}

uint32_t read_uint(const unsigned char* p, int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Calls fn(i, target index, pointer to value i) for each sparse entry of `a`; `elem` is the
// byte size of one value. Ranges are checked by check_accessor before any read.
template <class Fn>
void for_each_sparse(const tinygltf::Model& m, const tinygltf::Accessor& a, uint64_t elem, Fn fn) {
  const auto& s = a.sparse;
  const uint64_t isz = uint64_t(component_size(s.indices.componentType));
  for (int i = 0; i < s.count; ++i) {
    uint32_t k = read_uint(
        element_ptr(m, s.indices.bufferView, uint64_t(s.indices.byteOffset), isz, uint64_t(i)),
        s.indices.componentType);
    fn(i, k, element_ptr(m, s.values.bufferView, uint64_t(s.values.byteOffset), elem, uint64_t(i)));
  }
}

}  // namespace

uint64_t check_accessor(const tinygltf::Model& m, int index, const AccessorRule& rule,
                        const std::string& file, uint64_t max_elements) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    throw_input(file, "{}: accessor {} out of range ({} accessors)", rule.what, index,
                m.accessors.size());
  const auto& a = m.accessors[size_t(index)];
  std::string what = fmt::format("accessor {} ({})", index, rule.what);
  if (std::find(rule.types.begin(), rule.types.end(), a.type) == rule.types.end())
    throw_input(file, "{}: type {} not allowed", what, type_name(a.type));
  if (std::find(rule.components.begin(), rule.components.end(), a.componentType) ==
      rule.components.end())
    throw_input(file, "{}: wrong componentType {} ({}) for {}", what, a.componentType,
                component_name(a.componentType), rule.what);
  bool integer = a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (integer && rule.integers_normalized && !a.normalized)
    throw_input(file, "{}: integer {} must be normalized", what, rule.what);
  if (a.count == 0) throw_input(file, "{}: count 0", what);
  if (a.count > max_elements)
    throw_input(file, "{}: count {} exceeds the limit of {} elements", what, a.count, max_elements);
  uint64_t comp = uint64_t(component_size(a.componentType));
  uint64_t elem = comp * uint64_t(component_count(a.type));
  if (a.bufferView >= 0)
    check_range(m, file, what, a.bufferView, a.byteOffset, a.count, elem, comp, true);
  else if (a.byteOffset != 0)
    throw_input(file, "{}: byteOffset without a bufferView", what);
  if (a.bufferView < 0) {
    // Zero-initialised (then sparse) data: not backed by bytes, so bound it by the scene's
    // buffer data to keep a tiny file from declaring gigabytes.
    uint64_t total = 0;
    for (const auto& b : m.buffers) total += b.data.size();
    if (a.count > total)
      throw_input(file,
                  "{}: count {} without a bufferView exceeds the scene's buffer data ({} bytes)",
                  what, a.count, total);
  }
  if (a.sparse.isSparse) {
    const auto& s = a.sparse;
    if (s.count <= 0 || uint64_t(s.count) > a.count)
      throw_input(file, "{}: sparse count {} not in [1, count {}]", what, s.count, a.count);
    int ic = s.indices.componentType;
    if (ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      throw_input(file, "{}: sparse indices componentType {} invalid", what, ic);
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0)
      throw_input(file, "{}: negative sparse byteOffset", what);
    uint64_t isz = uint64_t(component_size(ic));
    check_range(m, file, what + " sparse indices", s.indices.bufferView,
                uint64_t(s.indices.byteOffset), uint64_t(s.count), isz, isz, false);
    check_range(m, file, what + " sparse values", s.values.bufferView,
                uint64_t(s.values.byteOffset), uint64_t(s.count), elem, comp, false);
    int64_t prev = -1;
    for_each_sparse(m, a, elem, [&](int i, uint32_t k, const unsigned char*) {
      if (k >= a.count || int64_t(k) <= prev)
        throw_input(file, "{}: sparse index {} at {} out of range or not increasing (count {})",
                    what, k, i, a.count);
      prev = k;
    });
  }
  return a.count;
}

std::vector<float> read_floats(const tinygltf::Model& m, int index, const std::string& file) {
  const auto& a = m.accessors[size_t(index)];
  const size_t nc = size_t(component_count(a.type));
  const uint64_t comp = uint64_t(component_size(a.componentType));
  const uint64_t elem = comp * nc;
  std::vector<float> out(a.count * nc, 0.0f);
  auto read_elem = [&](const unsigned char* p, size_t i) {
    for (size_t c = 0; c < nc; ++c)
      out[i * nc + c] = read_component(p + c * comp, a.componentType, a.normalized);
  };
  if (a.bufferView >= 0) {
    const auto& view = m.bufferViews[size_t(a.bufferView)];
    uint64_t stride = view.byteStride ? view.byteStride : elem;
    for (size_t i = 0; i < a.count; ++i)
      read_elem(element_ptr(m, a.bufferView, a.byteOffset, stride, i), i);
  }
  if (a.sparse.isSparse)
    for_each_sparse(m, a, elem, [&](int, uint32_t k, const unsigned char* p) { read_elem(p, k); });
  for (size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]))
      throw_input(file, "accessor {}: element {} is not finite ({})", index, i / nc, out[i]);
  return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& m, int index, const std::string& file) {
  (void)file;
  const auto& a = m.accessors[size_t(index)];
  std::vector<uint32_t> out(a.count, 0);
  const uint64_t comp = uint64_t(component_size(a.componentType));
  if (a.bufferView >= 0) {
    const auto& view = m.bufferViews[size_t(a.bufferView)];
    uint64_t stride = view.byteStride ? view.byteStride : comp;
    for (size_t i = 0; i < a.count; ++i)
      out[i] = read_uint(element_ptr(m, a.bufferView, a.byteOffset, stride, i), a.componentType);
  }
  if (a.sparse.isSparse)
    for_each_sparse(m, a, comp, [&](int, uint32_t k, const unsigned char* p) {
      out[k] = read_uint(p, a.componentType);
    });
  return out;
}

}  // namespace pano::gltf
