// io/obj.hpp, io/gltf.hpp, io/mesh_file.hpp: every OBJ index form, round trips, malformed
// files with their line, and the glTF animation (morph targets, positions, key times).
#define OPTIMARK_TINYGLTF_IMPLEMENTATION
#include <optimark/io/gltf.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include <optimark/io/mesh_file.hpp>
#include <optimark/io/obj.hpp>

#include "test_support.hpp"

using namespace optimark;

namespace {
/// One quad face, 10 mm wide, one corner raised 5 mm.
Mesh quad() {
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 5;
  m.faces.push_back({{0, 1, 2, 3}, {}, {}});
  return m;
}

/// `m` at the capture frames `frames`, frame i moved by i * step mm on every axis.
DrivenSequence moved(const Mesh& m, double frame_rate, const std::vector<Index>& frames, double step) {
  DrivenSequence seq;
  seq.frame_rate = frame_rate;
  seq.frames = frames;
  for (std::size_t f = 0; f < frames.size(); ++f) seq.positions.push_back(m.vertices.array() + step * double(f));
  return seq;
}
}  // namespace

TEST_SUITE("eval") {
  TEST_CASE("OBJ: every index form - negative indices - comments - continuation") {
    const std::string text =
        "# a quad and two triangles\n"
        "o face\nmtllib face.mtl\n"
        "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 \\\n 0\n"
        "vt 0 0\nvt 1\nvt 1 1 0\n"
        "vn 0 0 1\r\n"
        "g skin\ns 1\nusemtl skin\n"
        "f 1 2 3 4  # plain\n"
        "f 1/1 2/2 3/3\n"
        "f 1//1 3//1 4//1\n"
        "f -4/-3/-1 -3/-2/-1 -2/-1/-1\n"
        "l 1 2\np 1\n";
    const Mesh m = io::parse_obj(text, "t.obj");
    REQUIRE(m.vertices.rows() == 4);
    CHECK(m.vertices(3, 1) == 1.0);
    CHECK(m.vertices(3, 2) == 0.0);
    CHECK(m.texcoords.rows() == 3);
    CHECK(m.texcoords(1, 1) == 0.0);
    CHECK(m.normals.rows() == 1);
    REQUIRE(m.faces.size() == 4);
    CHECK(m.faces[0].vertex == std::vector<Index>{0, 1, 2, 3});
    CHECK(m.faces[0].texcoord.empty());
    CHECK(m.faces[1].texcoord == std::vector<Index>{0, 1, 2});
    CHECK(m.faces[2].normal == std::vector<Index>{0, 0, 0});
    CHECK(m.faces[2].texcoord.empty());
    CHECK(m.faces[3].vertex == std::vector<Index>{0, 1, 2});
    CHECK(m.faces[3].texcoord == std::vector<Index>{0, 1, 2});
    CHECK(m.faces[3].normal == std::vector<Index>{0, 0, 0});
    validate_mesh(m);
    CHECK(triangulate(m).rows() == 5);

    // Round trip, also with deformed positions.
    const Mesh back = io::parse_obj(io::format_obj(m, nullptr, {"optimark test"}));
    CHECK((back.vertices - m.vertices).norm() == 0);
    CHECK((back.texcoords - m.texcoords).norm() == 0);
    REQUIRE(back.faces.size() == m.faces.size());
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      CHECK(back.faces[f].vertex == m.faces[f].vertex);
      CHECK(back.faces[f].texcoord == m.faces[f].texcoord);
      CHECK(back.faces[f].normal == m.faces[f].normal);
    }
    Eigen::MatrixXd moved = m.vertices.array() + 0.123456789;
    const Mesh mb = io::parse_obj(io::format_obj(m, &moved));
    CHECK((mb.vertices - moved).norm() < 1e-8);
    const auto p = optimark_test::temp_path("rt.obj");
    io::write_obj(p.string(), m);
    CHECK(io::read_mesh(p.string()).faces.size() == 4);
  }

  TEST_CASE("malformed OBJ: the error names the line and what was expected") {
    const auto err = [](const std::string& text, const std::string& what) {
      CHECK_THROWS_WITH_AS(io::parse_obj(text, "bad.obj"), doctest::Contains(what.c_str()), parse_error);
    };
    err("v 0 0 0\nv 1 x 0\n", "bad.obj, line 2: expected a finite number, found 'x'");
    err("v 0 0\n", "line 1: 'v' needs x y z");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "line 4: 'f' needs at least 3 corners");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: vertex index 4 refers to no vertex (3 defined so far)");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "line 4: vertex index 0 (OBJ indices start at 1)");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "line 4: vertex index -4 refers to no vertex");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3\n", "line 5: corner '2' mixes index forms");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", "line 4: texcoord index 1 refers to no texcoord");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2/1 3/1\n", "line 4: expected a texcoord index, found 'a'");
    err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", "more than two '/'");
    err("# nothing\n\nv 0 0 0\ncurv 0 1\n", "line 4: unknown statement 'curv'");
    err("vn 0 1\n", "line 1: 'vn' needs x y z");
    err("vt\n", "line 1: 'vt' needs u");
    err("v 0 0 nan\n", "line 1: expected a finite number, found 'nan'");
    err("# only a comment\n", "no vertex");
    CHECK_THROWS_WITH_AS(io::read_mesh("face.ply"), doctest::Contains("[optimark.mesh.unknown_format]"), invalid_input);
    CHECK_THROWS_AS(io::read_obj(optimark_test::temp_path("absent.obj").string()), io_error);
  }

  TEST_CASE("glTF round trip: one morph target per frame - positions - key times") {
    const Mesh m = quad();
    const DrivenSequence seq = moved(m, 60, {10, 15, 20}, 0.5);
    for (const char* name : {"anim.gltf", "anim.glb"}) {
      const auto p = optimark_test::temp_path(name);
      io::write_gltf_animation(p.string(), m, seq);
      const io::GltfMesh g = io::read_gltf_mesh(p.string());
      CHECK((g.mesh.vertices - m.vertices).norm() < 1e-5);  // float metres: ~1e-6 mm at 10 mm
      REQUIRE(g.mesh.faces.size() == 2);  // the quad, fan-triangulated
      CHECK(g.mesh.faces[1].vertex == std::vector<Index>{0, 2, 3});
      REQUIRE(g.morph_targets.size() == 3);
      for (std::size_t f = 0; f < 3; ++f)
        CHECK((m.vertices + g.morph_targets[f] - seq.positions[f]).norm() < 1e-5);
      REQUIRE(g.key_times.size() == 3);
      CHECK(g.key_times[0] == doctest::Approx(0));
      CHECK(g.key_times[2] == doctest::Approx(10.0 / 60).epsilon(1e-6));
      CHECK(io::read_mesh(p.string()).vertices.rows() == 4);
    }
    const std::string text = io::format_gltf_animation(m, seq);
    CHECK(text.find("\"targetNames\"") != std::string::npos);
    CHECK(text.find("frame_15") != std::string::npos);
    CHECK(text.find("data:application/octet-stream;base64,") != std::string::npos);
    // A point set (no faces) is written as POINTS and read back as such.
    Mesh pts = m;
    pts.faces.clear();
    const auto pp = optimark_test::temp_path("points.gltf");
    io::write_gltf_animation(pp.string(), pts, seq);
    const io::GltfMesh gp = io::read_gltf_mesh(pp.string());
    CHECK(gp.mesh.faces.empty());
    CHECK(gp.mesh.vertices.rows() == 4);
  }

  TEST_CASE("glTF is in metres: written in m - read back in mm - other units on request") {
    Mesh m;
    m.vertices.resize(3, 3);
    m.vertices << -40, 0, 1000, 60, 0, 1000, 0, 80, 1020;  // mm
    m.faces.push_back({{0, 1, 2}, {}, {}});
    DrivenSequence seq;
    seq.frames = {0};
    seq.positions.push_back(m.vertices);
    seq.positions[0](2, 1) += 5;  // vertex 2 up 5 mm
    const auto j = nlohmann::json::parse(io::format_gltf_animation(m, seq));
    const auto& pos = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
    // Hand-derived: the bounding box in metres.
    CHECK(pos["min"][0].get<double>() == doctest::Approx(-0.040));
    CHECK(pos["max"][0].get<double>() == doctest::Approx(0.060));
    CHECK(pos["max"][1].get<double>() == doctest::Approx(0.080));
    CHECK(pos["min"][2].get<double>() == doctest::Approx(1.000));
    CHECK(pos["max"][2].get<double>() == doctest::Approx(1.020));
    const auto& target = j["accessors"][j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<int>()];
    CHECK(target["max"][1].get<double>() == doctest::Approx(0.005));

    const auto p = optimark_test::temp_path("units.gltf");
    io::write_gltf_animation(p.string(), m, seq);
    const io::GltfMesh mm = io::read_gltf_mesh(p.string());  // default: metres -> mm
    CHECK(mm.mesh.vertices(1, 0) == doctest::Approx(60).epsilon(1e-6));
    CHECK(mm.mesh.vertices(2, 2) == doctest::Approx(1020).epsilon(1e-6));
    CHECK(mm.morph_targets[0](2, 1) == doctest::Approx(5).epsilon(1e-5));
    // A non-conforming centimetre file: its values are 0.06 "cm" -> 0.6 mm.
    CHECK(io::read_gltf(p.string(), 10.0).vertices(1, 0) == doctest::Approx(0.6).epsilon(1e-6));
    CHECK(io::read_mesh(p.string(), 10.0).vertices(1, 0) == doctest::Approx(0.6).epsilon(1e-6));
    CHECK(io::read_mesh(p.string()).vertices(1, 0) == doctest::Approx(60).epsilon(1e-6));
    CHECK(io::default_mm_per_unit("a.GLB") == 1000.0);
    CHECK(io::default_mm_per_unit("a.obj") == 1.0);
    CHECK_THROWS_WITH_AS(io::read_gltf(p.string(), 0.0), doctest::Contains("[optimark.gltf.units]"), invalid_input);
    CHECK_THROWS_WITH_AS(io::format_gltf_animation(m, seq, false, "x", -1.0),
                         doctest::Contains("[optimark.gltf.units]"), invalid_input);
    // OBJ has no unit: mm unless told (a centimetre OBJ from Maya: 10 mm per unit).
    const auto o = optimark_test::temp_path("units.obj");
    io::write_obj(o.string(), m);
    CHECK(io::read_mesh(o.string()).vertices(1, 0) == 60.0);
    CHECK(io::read_mesh(o.string(), 10.0).vertices(1, 0) == 600.0);
    CHECK_THROWS_WITH_AS(io::read_mesh(o.string(), std::nan("")), doctest::Contains("[optimark.mesh.units]"),
                         invalid_input);
  }

  TEST_CASE("mesh verbs: parse_X from memory = read_X from a file - write_X writes format_X") {
    const Mesh m = quad();
    const DrivenSequence seq = moved(m, 30, {0, 1}, 2.0);
    // OBJ, in centimetres: 10 mm per unit on both forms.
    const auto o = optimark_test::temp_path("verbs.obj");
    io::write_obj(o.string(), m);
    const std::string obj = optimark_test::read_text(o);
    CHECK(obj == io::format_obj(m));
    CHECK(io::parse_mesh(obj, "verbs.obj", 10.0).vertices == io::read_mesh(o.string(), 10.0).vertices);
    CHECK(io::parse_mesh(obj, "verbs.obj").vertices == m.vertices);
    // glTF: the extension decides binary, in any case; parse_gltf is parse_gltf_mesh's mesh.
    const auto g = optimark_test::temp_path("verbs.GLB");
    io::write_gltf_animation(g.string(), m, seq);
    const std::string glb = optimark_test::read_text(g);
    CHECK(glb.compare(0, 4, "glTF") == 0);
    CHECK(glb == io::format_gltf_animation(m, seq, true));
    CHECK(io::parse_gltf(glb, "verbs.glb").vertices == io::parse_gltf_mesh(glb, "verbs.glb").mesh.vertices);
    CHECK(io::parse_mesh(glb, "verbs.glb").vertices == io::read_mesh(g.string()).vertices);
    CHECK((io::parse_mesh(glb, "verbs.glb").vertices - m.vertices).norm() < 1e-5);  // float metres
    CHECK_THROWS_WITH_AS(io::parse_mesh(obj, "verbs.ply"), doctest::Contains("[optimark.mesh.unknown_format]"),
                         invalid_input);
  }

  TEST_CASE("glTF node transforms place the mesh: parent translation then rotation and scale") {
    Mesh m;
    m.vertices.resize(3, 3);
    m.vertices << 10, 0, 0, 0, 10, 5, 0, 0, 0;  // mm
    m.faces.push_back({{0, 1, 2}, {}, {}});
    DrivenSequence seq;
    seq.frames = {0};
    seq.positions.push_back(m.vertices);
    seq.positions[0](0, 0) += 1;  // vertex 0: +1 mm in x
    auto j = nlohmann::json::parse(io::format_gltf_animation(m, seq));
    // Node 0 (the mesh): scale 2, then 90 degrees about z; node 1, its parent: +0.1 m in x.
    const double h = std::sqrt(0.5);
    j["nodes"][0]["scale"] = {2, 2, 2};
    j["nodes"][0]["rotation"] = {0, 0, h, h};
    j["nodes"].push_back({{"name", "root"}, {"translation", {0.1, 0, 0}}, {"children", {0}}});
    j["scenes"][0]["nodes"] = {1};
    // The morph delta's accessor doubles as a NORMAL attribute: (0.001, 0, 0) at vertex 0.
    auto& prim = j["meshes"][0]["primitives"][0];
    prim["attributes"]["NORMAL"] = prim["targets"][0]["POSITION"];
    const auto p = optimark_test::temp_path("placed.gltf");
    optimark_test::write_text(p, j.dump());
    const io::GltfMesh g = io::read_gltf_mesh(p.string());
    // Hand-derived, in m then mm: v0 (0.01, 0, 0) -> S (0.02, 0, 0) -> R (0, 0.02, 0)
    // -> T (0.1, 0.02, 0); v1 (0, 0.01, 0.005) -> (0, 0.02, 0.01) -> (-0.02, 0, 0.01) -> (0.08, 0, 0.01).
    const Eigen::Vector3d v0 = g.mesh.vertices.row(0), v1 = g.mesh.vertices.row(1), v2 = g.mesh.vertices.row(2);
    CHECK((v0 - Eigen::Vector3d(100, 20, 0)).norm() < 1e-4);
    CHECK((v1 - Eigen::Vector3d(80, 0, 10)).norm() < 1e-4);
    CHECK((v2 - Eigen::Vector3d(100, 0, 0)).norm() < 1e-4);
    // The delta by the linear part only: (0.001, 0, 0) m -> (0, 0.002, 0) m = 2 mm along y.
    REQUIRE(g.morph_targets.size() == 1);
    CHECK((Eigen::Vector3d(g.morph_targets[0].row(0)) - Eigen::Vector3d(0, 2, 0)).norm() < 1e-4);
    // Normals by the inverse transpose, unit length: x turns into y.
    REQUIRE(g.mesh.normals.rows() == 3);
    CHECK((Eigen::Vector3d(g.mesh.normals.row(0)) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-6);
    CHECK(g.node_transform(0, 3) == doctest::Approx(0.1));
    // A matrix node gives the same placement.
    Eigen::Matrix4d w = g.node_transform;
    j["nodes"][0].erase("scale");
    j["nodes"][0].erase("rotation");
    j["nodes"][1].erase("translation");
    std::vector<double> cm;
    for (int k = 0; k < 16; ++k) cm.push_back(w(k % 4, k / 4));
    j["nodes"][0]["matrix"] = cm;
    optimark_test::write_text(p, j.dump());
    CHECK((io::read_gltf_mesh(p.string()).mesh.vertices - g.mesh.vertices).norm() < 1e-9);
    // A singular transform is refused with its reason.
    j["nodes"][0]["matrix"] = std::vector<double>(16, 0.0);
    optimark_test::write_text(p, j.dump());
    CHECK_THROWS_WITH_AS(io::read_gltf_mesh(p.string()), doctest::Contains("[optimark.gltf.transform]"), parse_error);
    // Our own files carry no transform: identity.
    const auto own = optimark_test::temp_path("own.gltf");
    io::write_gltf_animation(own.string(), m, seq);
    CHECK(io::read_gltf_mesh(own.string()).node_transform.isIdentity(0));
  }

  TEST_CASE("glTF hostile accessors: past the view - short stride - per-vertex counts - NaN - external buffers") {
    // A hand-made file: three positions (m) then three normals, in an external buffer.
    const std::vector<float> data = {0, 0, 0, 0.01f, 0, 0, 0, 0.02f, 0.005f, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const auto dir = optimark_test::temp_path("gltf_hostile");
    std::filesystem::create_directories(dir);
    const auto bin = dir / "ext.bin";
    const auto write_bin = [&](const std::vector<float>& v) {
      optimark_test::write_text(bin, std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4));
    };
    write_bin(data);
    const nlohmann::json base = {
        {"asset", {{"version", "2.0"}}},
        {"buffers", {{{"byteLength", 72}, {"uri", "ext.bin"}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                         {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 36}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                       {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"mode", 4}}}}}}}};
    const auto p = dir / "hostile.gltf";
    const auto read = [&](const nlohmann::json& j) {
      optimark_test::write_text(p, j.dump());
      return io::read_gltf_mesh(p.string());
    };
    const auto refused = [&](const nlohmann::json& j) -> std::string {
      try {
        (void)read(j);
      } catch (const parse_error& e) {
        CHECK(e.file() == p.string());
        return e.id() + ": " + e.what();
      }
      return "accepted";
    };
    // The file as made: positions in mm (hand-derived: 0.01 m = 10 mm), one triangle.
    const io::GltfMesh g = read(base);
    REQUIRE(g.mesh.vertex_count() == 3);
    CHECK(g.mesh.vertices(1, 0) == doctest::Approx(10.0));
    CHECK(g.mesh.vertices(2, 2) == doctest::Approx(5.0));
    CHECK(g.mesh.normals.rows() == 3);
    CHECK(g.mesh.faces.size() == 1);
    // From memory no file is read: the external buffer is refused, an embedded one is not.
    CHECK_THROWS_WITH_AS(io::parse_gltf_mesh(base.dump(), "mem.gltf"), doctest::Contains("[optimark.gltf.read]"),
                         parse_error);
    Mesh tri;
    tri.vertices = g.mesh.vertices;
    tri.faces.push_back({{0, 1, 2}, {}, {}});
    DrivenSequence seq;
    seq.frames = {0};
    seq.positions = {tri.vertices};
    const io::GltfMesh mem = io::parse_gltf_mesh(io::format_gltf_animation(tri, seq, true), "mem.glb");
    CHECK((mem.mesh.vertices - tri.vertices).norm() < 1e-4);

    nlohmann::json j = base;
    j["accessors"][0]["count"] = 4;  // 48 bytes from a 36-byte view (the old check used the buffer)
    CHECK(refused(j).find("gltf.accessor: ") == 0);
    CHECK(refused(j).find("reads past its buffer view") != std::string::npos);
    j["accessors"][0]["count"] = 1537228672809129301ull;  // 12 * (count - 1) wraps around 2^64
    CHECK(refused(j).find("gltf.accessor: ") == 0);
    j = base;
    j["bufferViews"][0]["byteStride"] = 8;  // shorter than a VEC3 of floats
    CHECK(refused(j).find("is shorter than its element") != std::string::npos);
    j = base;
    j["accessors"][1]["count"] = 2;
    CHECK(refused(j).find("NORMAL has 2 elements for the 3 positions") != std::string::npos);
    j = base;
    j["bufferViews"][1]["byteOffset"] = 48;  // 48 + 36 > the 72-byte buffer
    CHECK(refused(j).find("gltf.accessor: ") == 0);
    std::vector<float> nan = data;
    nan[4] = std::nanf("");
    write_bin(nan);
    CHECK(refused(base).find("gltf.not_finite: ") == 0);
    write_bin(data);
    CHECK(refused(base) == "accepted");
    // The writer refuses what a float cannot hold, and NaN.
    tri.vertices(0, 0) = 1e42;  // mm = 1e39 m > FLT_MAX
    seq.positions = {tri.vertices};
    CHECK_THROWS_WITH_AS(io::format_gltf_animation(tri, seq), doctest::Contains("[optimark.gltf.range]"),
                         invalid_input);
    tri.vertices(0, 0) = 0;
    seq.positions = {tri.vertices};
    seq.positions[0](1, 1) = std::nan("");
    CHECK_THROWS_WITH_AS(io::format_gltf_animation(tri, seq), doctest::Contains("[optimark.gltf.not_finite]"),
                         invalid_input);
  }

  TEST_CASE("glTF errors: not glTF - no frames - wrong sizes") {
    const auto p = optimark_test::temp_path("bad.gltf");
    optimark_test::write_text(p, "{\"asset\": 3}");
    CHECK_THROWS_WITH_AS(io::read_gltf(p.string()), doctest::Contains("[optimark.gltf.read]"), parse_error);
    optimark_test::write_text(p, R"({"asset": {"version": "2.0"}})");
    CHECK_THROWS_WITH_AS(io::read_gltf(p.string()), doctest::Contains("[optimark.gltf.no_mesh]"), parse_error);
    Mesh m;
    m.vertices = Eigen::MatrixXd::Zero(3, 3);
    DrivenSequence seq;
    CHECK_THROWS_WITH_AS(io::format_gltf_animation(m, seq), doctest::Contains("[optimark.gltf.empty]"), invalid_input);
    seq.positions.push_back(Eigen::MatrixXd::Zero(2, 3));
    CHECK_THROWS_WITH_AS(io::format_gltf_animation(m, seq), doctest::Contains("[optimark.gltf.size]"), invalid_input);
    m.faces.push_back({{0, 1, 5}, {}, {}});
    CHECK_THROWS_WITH_AS(validate_mesh(m), doctest::Contains("vertex index 5 outside [0, 3)"), invalid_input);
  }
}
