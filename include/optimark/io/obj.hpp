// Wavefront OBJ in and out (our subset): the mesh that influence weights are computed for and
// that drive() deforms, and the deformed frames as an OBJ sequence.
//
// Read:
//   v x y z [w | r g b]     vertex (only x y z are kept), mm
//   vt u [v [w]]            texture coordinate (u, v kept; v = 0 when absent)
//   vn x y z                normal
//   f c c c ...             polygon, >= 3 corners; every corner in one form of v, v/vt, v//vn,
//                           v/vt/vn (one form per face); indices 1-based, negative = relative to
//                           the elements defined so far (-1 = the last one)
//   # ...                   comment (also after a statement); blank lines; a line ending in a
//                           backslash continues on the next
//   o g s usemtl mtllib l p vp   accepted and ignored (groups, smoothing, materials, lines,
//                           points, parameter-space vertices)
// Anything else is an error, as are malformed numbers, index 0, indices outside the elements
// defined so far, and mixed corner forms: parse_error "obj.*" with "line N".
//
// Write (write_obj, or format_obj for the text): v (and vt, vn when present) then f in the
// mesh's corner forms, %.9g. read_obj / parse_obj return the Mesh: no warnings, any
// irregularity is a parse_error.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "../errors.hpp"
#include "../rig/mesh.hpp"
#include "detail/file_io.hpp"
#include "detail/text.hpp"

namespace optimark {
namespace io {

namespace detail {

inline std::vector<std::string> obj_tokens(const std::string& line) { return split_words(line, " \t"); }

inline double obj_number(const std::string& token, const std::string& file, Index line) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size() || !std::isfinite(v) || errno == ERANGE)
    throw parse_error("obj.number", file, "line " + std::to_string(line), "expected a finite number, found '" + token + "'");
  return v;
}

/// 1-based or negative OBJ index -> 0-based, checked against the `count` elements defined so far.
inline Index obj_index(const std::string& token, Index count, const char* what, const std::string& file, Index line) {
  const std::string where = "line " + std::to_string(line);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(token.c_str(), &end, 10);
  if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE)
    throw parse_error("obj.index", file, where, std::string("expected a ") + what + " index, found '" + token + "'");
  if (v == 0) throw parse_error("obj.index", file, where, std::string(what) + " index 0 (OBJ indices start at 1)");
  const Index i = v > 0 ? Index(v - 1) : count + Index(v);
  if (i < 0 || i >= count)
    throw parse_error("obj.index", file, where,
                      std::string(what) + " index " + token + " refers to no " + what + " (" + std::to_string(count) +
                          " defined so far)");
  return i;
}

}  // namespace detail

/// Parses OBJ text (see the top of this header). `name` is used in messages.
inline Mesh parse_obj(const std::string& text, const std::string& name = "<obj>") {
  std::vector<double> v, vt, vn;
  Mesh mesh;
  Index line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    // One logical line (backslash continuation), numbered by its first physical line.
    std::string line;
    const Index first_line = line_no + 1;
    std::string part;
    while (detail::next_line(text, pos, part)) {
      ++line_no;
      if (!part.empty() && part.back() == '\\') {
        part.pop_back();
        line += part + " ";
        continue;
      }
      line += part;
      break;
    }
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> tok = detail::obj_tokens(line);
    if (tok.empty()) continue;
    const std::string where = "line " + std::to_string(first_line);
    const std::string& key = tok[0];
    const std::size_t n = tok.size() - 1;
    if (key == "v") {
      if (n != 3 && n != 4 && n != 6 && n != 7)
        throw parse_error("obj.vertex", name, where,
                          "'v' needs x y z (optionally w, or r g b), found " + std::to_string(n) + " value(s)");
      for (std::size_t i = 1; i <= 3; ++i) v.push_back(detail::obj_number(tok[i], name, first_line));
      for (std::size_t i = 4; i <= n; ++i) detail::obj_number(tok[i], name, first_line);
    } else if (key == "vt") {
      if (n < 1 || n > 3)
        throw parse_error("obj.texcoord", name, where, "'vt' needs u [v [w]], found " + std::to_string(n) + " value(s)");
      vt.push_back(detail::obj_number(tok[1], name, first_line));
      vt.push_back(n >= 2 ? detail::obj_number(tok[2], name, first_line) : 0.0);
      if (n == 3) detail::obj_number(tok[3], name, first_line);
    } else if (key == "vn") {
      if (n != 3) throw parse_error("obj.normal", name, where, "'vn' needs x y z, found " + std::to_string(n) + " value(s)");
      for (std::size_t i = 1; i <= 3; ++i) vn.push_back(detail::obj_number(tok[i], name, first_line));
    } else if (key == "f") {
      if (n < 3) throw parse_error("obj.face", name, where, "'f' needs at least 3 corners, found " + std::to_string(n));
      MeshFace face;
      int form = -1;  // 0 v, 1 v/vt, 2 v//vn, 3 v/vt/vn
      for (std::size_t i = 1; i <= n; ++i) {
        const std::string& c = tok[i];
        const std::size_t s1 = c.find('/');
        const std::size_t s2 = s1 == std::string::npos ? std::string::npos : c.find('/', s1 + 1);
        if (s2 != std::string::npos && c.find('/', s2 + 1) != std::string::npos)
          throw parse_error("obj.face", name, where, "corner '" + c + "' has more than two '/'");
        int f = 0;
        std::string sv = c, st, sn;
        if (s1 != std::string::npos) {
          sv = c.substr(0, s1);
          if (s2 == std::string::npos) {
            st = c.substr(s1 + 1);
            f = 1;
          } else {
            st = c.substr(s1 + 1, s2 - s1 - 1);
            sn = c.substr(s2 + 1);
            f = st.empty() ? 2 : 3;
          }
        }
        if (form >= 0 && f != form)
          throw parse_error("obj.face", name, where, "corner '" + c + "' mixes index forms (v, v/vt, v//vn, v/vt/vn) within one face");
        form = f;
        face.vertex.push_back(detail::obj_index(sv, Index(v.size() / 3), "vertex", name, first_line));
        if (f == 1 || f == 3) face.texcoord.push_back(detail::obj_index(st, Index(vt.size() / 2), "texcoord", name, first_line));
        if (f == 2 || f == 3) face.normal.push_back(detail::obj_index(sn, Index(vn.size() / 3), "normal", name, first_line));
      }
      mesh.faces.push_back(std::move(face));
    } else if (key == "o" || key == "g" || key == "s" || key == "usemtl" || key == "mtllib" || key == "l" ||
               key == "p" || key == "vp") {
      continue;
    } else {
      throw parse_error("obj.statement", name, where,
                        "unknown statement '" + key + "' (expected v, vt, vn, f, or one of o g s usemtl mtllib l p vp)");
    }
  }
  const auto to_matrix = [](const std::vector<double>& d, Index cols) {
    Eigen::MatrixXd m(Index(d.size()) / cols, cols);
    for (Index r = 0; r < m.rows(); ++r)
      for (Index c = 0; c < cols; ++c) m(r, c) = d[std::size_t(r * cols + c)];
    return m;
  };
  mesh.vertices = to_matrix(v, 3);
  mesh.texcoords = to_matrix(vt, 2);
  mesh.normals = to_matrix(vn, 3);
  if (mesh.vertices.rows() == 0) throw parse_error("obj.empty", name, "", "no vertex ('v') in the file");
  return mesh;
}

/// Reads an OBJ file (see the top of this header). Throws io_error, parse_error.
inline Mesh read_obj(const std::string& path) { return parse_obj(read_file(path), path); }

/// OBJ text of `mesh`; with `positions` (size = [V, 3]) those replace the mesh's vertices
/// (a deformed frame). `comment` lines are written first, each prefixed "# ".
inline std::string format_obj(const Mesh& mesh, const Eigen::MatrixXd* positions = nullptr,
                              const std::vector<std::string>& comment = {}) {
  const Eigen::MatrixXd& p = positions ? *positions : mesh.vertices;
  if (p.rows() != mesh.vertices.rows() || p.cols() != 3)
    throw invalid_input("obj.size", "format_obj: positions are [" + std::to_string(p.rows()) + ", " +
                                        std::to_string(p.cols()) + "], the mesh has " +
                                        std::to_string(mesh.vertices.rows()) + " vertices");
  std::string out;
  char buf[128];
  for (const auto& c : comment) out += "# " + c + "\n";
  for (Index i = 0; i < p.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p(i, 0), p(i, 1), p(i, 2));
    out += buf;
  }
  for (Index i = 0; i < mesh.texcoords.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", mesh.texcoords(i, 0), mesh.texcoords(i, 1));
    out += buf;
  }
  for (Index i = 0; i < mesh.normals.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "vn %.9g %.9g %.9g\n", mesh.normals(i, 0), mesh.normals(i, 1), mesh.normals(i, 2));
    out += buf;
  }
  for (const MeshFace& f : mesh.faces) {
    out += "f";
    for (std::size_t c = 0; c < f.vertex.size(); ++c) {
      out += " " + std::to_string(f.vertex[c] + 1);
      if (!f.texcoord.empty() || !f.normal.empty()) out += "/";
      if (!f.texcoord.empty()) out += std::to_string(f.texcoord[c] + 1);
      if (!f.normal.empty()) out += "/" + std::to_string(f.normal[c] + 1);
    }
    out += "\n";
  }
  return out;
}

inline void write_obj(const std::string& path, const Mesh& mesh, const Eigen::MatrixXd* positions = nullptr,
                      const std::vector<std::string>& comment = {}) {
  write_file(path, format_obj(mesh, positions, comment));
}

}  // namespace io
}  // namespace optimark
