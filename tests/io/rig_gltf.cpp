// io/rig_gltf.hpp: a rig written and read back, its units and names by hand, sparse targets,
// a take's animation, and refused files (cut anywhere, not a rig).
#include <doctest/doctest.h>

#include <optimark/io/gltf.hpp>
#include <optimark/io/rig_gltf.hpp>
#include <optimark/rig/fit_rig.hpp>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"

using namespace optimark;

namespace {
/// Two markers, three vertices: vertex 0 follows a's x (1:1) and y (0.5 into its y); vertex 2
/// follows b's z at 2 into its z; vertex 1 nothing; c = 0.25 mm on vertex 0's x.
DrivingModel hand_rig() {
  DrivingModel m;
  m.model = "sparse";
  m.markers = {"a", "b"};
  m.marker_rest = Eigen::MatrixXd::Zero(2, 3);
  m.marker_rest(1, 2) = 7;
  m.rest.resize(3, 3);
  m.rest << 0, 0, 0, 10, 0, 0, 0, 10, 0;
  m.offset = Eigen::RowVectorXd::Zero(9);
  m.offset(0) = 0.25;
  m.weights.resize(6, 9);
  m.weights.insert(0, 0) = 1;
  m.weights.insert(1, 1) = 0.5;
  m.weights.insert(5, 8) = 2;
  m.weights.makeCompressed();
  m.ridge = 1e-3;
  m.max_markers = 1;
  m.fit.source = "hand";
  m.fit.rmse_mm = 0.5;
  return m;
}

/// The JSON chunk of a .glb.
nlohmann::json glb_json(const std::string& glb) {
  std::uint32_t n = 0;
  std::memcpy(&n, glb.data() + 12, 4);
  return nlohmann::json::parse(glb.substr(20, n));
}
}  // namespace

TEST_SUITE("io") {
  TEST_CASE("rig glTF: names, units and sparse targets by hand, and read back") {
    const DrivingModel m = hand_rig();
    const std::vector<MeshFace> faces = {MeshFace{{0, 1, 2}, {}, {}}};
    const std::string glb = io::format_rig_gltf(m, faces);
    const nlohmann::json j = glb_json(glb);
    const auto& mesh = j["meshes"][0];
    CHECK(mesh["extras"]["targetNames"] == nlohmann::json({"a.x", "a.y", "a.z", "b.x", "b.y", "b.z"}));
    CHECK(mesh["extras"]["optimark"]["format"] == "optimark-rig");
    CHECK(mesh["extras"]["optimark"]["model"] == "sparse");
    CHECK(mesh["extras"]["optimark"]["markers"] == nlohmann::json({"a", "b"}));
    CHECK(mesh["extras"]["optimark"]["held_out"]["rmse_mm"] == 0.5);
    CHECK(mesh["extras"]["optimark"]["marker_rest_mm"][1][2] == 7.0);
    const auto& prim = mesh["primitives"][0];
    REQUIRE(prim["targets"].size() == 6);
    // Target a.x moves vertex 0 only (1 of 3: sparse), by 1 mm per mm = 0.001 m in x.
    const auto& ax = j["accessors"][prim["targets"][0]["POSITION"].get<int>()];
    CHECK(ax.contains("sparse"));
    CHECK(!ax.contains("bufferView"));
    CHECK(ax["sparse"]["count"] == 1);
    CHECK(ax["max"][0].get<double>() == doctest::Approx(0.001));
    CHECK(ax["min"][0].get<double>() == 0.0);
    // Target a.z moves nothing: neither a buffer view nor sparse (zeros).
    const auto& az = j["accessors"][prim["targets"][2]["POSITION"].get<int>()];
    CHECK(!az.contains("sparse"));
    CHECK(!az.contains("bufferView"));
    // The base mesh is rest + c, in metres.
    const auto& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
    CHECK(pos["min"][0].get<double>() == 0.0);
    CHECK(pos["max"][0].get<double>() == doctest::Approx(0.010));

    const io::RigFile back = io::parse_rig_gltf(glb, "hand.glb");
    CHECK(back.model.markers == m.markers);
    CHECK(back.model.model == "sparse");
    CHECK(back.model.ridge == 1e-3);
    CHECK(back.model.max_markers == 1);
    CHECK(back.mesh.faces.size() == 1);
    CHECK(back.mesh.vertices(0, 0) == doctest::Approx(0.25));  // rest + c, mm
    CHECK(back.mesh.vertices(2, 1) == doctest::Approx(10.0));
    CHECK(back.animation_frames == 0);
    CHECK(back.info == nlohmann::ordered_json::parse(mesh["extras"]["optimark"].dump()));
    // The same driven positions to float precision.
    Eigen::MatrixXd d(2, 6);
    d << 1, 2, 3, 4, 5, 6,  //
        -1, 0, 0.5, 0, 0, -2;
    for (Index t = 0; t < 2; ++t) {
      const Eigen::MatrixXd a = m.positions(d.row(t)), b = back.model.positions(d.row(t));
      CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-6);
    }
    CHECK(back.model.positions(d.row(0))(2, 2) == doctest::Approx(12.0).epsilon(1e-6));  // 0 + 2 * 6
    // Any glTF reader reads the sparse targets: io/gltf.hpp's mesh reader gives the same deltas
    // (mm per mm: 1 for a.x on vertex 0, 2 for b.z on vertex 2, zeros for a.z).
    const io::GltfMesh g = io::parse_gltf_mesh(glb, "hand.glb");
    REQUIRE(g.morph_targets.size() == 6);
    CHECK(g.morph_targets[0](0, 0) == doctest::Approx(1.0));
    CHECK(g.morph_targets[0].bottomRows(2).isZero(0));
    CHECK(g.morph_targets[1](0, 1) == doctest::Approx(0.5));
    CHECK(g.morph_targets[2].isZero(0));
    CHECK(g.morph_targets[5](2, 2) == doctest::Approx(2.0));
    CHECK(g.mesh.vertex_count() == 3);
    // Written again from what was read: the same bytes.
    CHECK(io::format_rig_gltf(back.model, back.mesh.faces, true, nullptr, &back.info) == glb);
  }

  TEST_CASE("rig glTF: weight unit cm: targets per cm, weights in cm, read back per mm") {
    DrivingModel m = hand_rig();
    io::RigAnimation take;
    take.times = {0.0, 0.5};
    take.weights.resize(2, 6);
    take.weights << 30, 2, 3, 4, 5, -60,  // 30 mm and -60 mm: beyond Blender's +-10 in mm
        -1, 0, 0.5, 0, 0, -2;
    const std::string mm = io::format_rig_gltf(m, {}, true, &take);
    m.weight_unit_mm = 10;
    const std::string cm = io::format_rig_gltf(m, {}, true, &take);
    const nlohmann::json a = glb_json(mm), b = glb_json(cm);
    CHECK(!a["meshes"][0]["extras"]["optimark"].contains("weight_unit_mm"));
    CHECK(b["meshes"][0]["extras"]["optimark"]["weight_unit_mm"] == 10.0);
    CHECK(b["meshes"][0]["extras"]["optimark"]["units"]["weights"] == "cm of marker displacement from its rest frame");
    // a.x: 1 mm per mm = 0.001 m per mm, so 0.01 m per cm.
    const auto target0 = [](const nlohmann::json& j) {
      return j["accessors"][j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<int>()]["max"][0].get<double>();
    };
    CHECK(target0(a) == doctest::Approx(0.001));
    CHECK(target0(b) == doctest::Approx(0.01));
    // The take's weights, read from the binary chunk: mm / 10 (30 mm -> 3, -60 mm -> -6).
    const auto weights = [](const std::string& glb, const nlohmann::json& j) {
      const auto& acc = j["accessors"][j["animations"][0]["samplers"][0]["output"].get<int>()];
      const auto& view = j["bufferViews"][acc["bufferView"].get<int>()];
      std::uint32_t n = 0;
      std::memcpy(&n, glb.data() + 12, 4);
      const std::size_t at = 20 + n + 8 + view.value("byteOffset", 0) + acc.value("byteOffset", 0);
      std::vector<float> w(acc["count"].get<std::size_t>());
      std::memcpy(w.data(), glb.data() + at, 4 * w.size());
      return w;
    };
    const std::vector<float> wa = weights(mm, a), wb = weights(cm, b);
    REQUIRE(wa.size() == 12);
    REQUIRE(wb.size() == 12);
    for (std::size_t i = 0; i < 12; ++i)
      CHECK(wb[i] == doctest::Approx(take.weights(Index(i / 6), Index(i % 6)) / 10).epsilon(1e-6));
    CHECK(wa[0] == doctest::Approx(30.0));
    CHECK(wb[0] == doctest::Approx(3.0));
    CHECK(wb[5] == doctest::Approx(-6.0));
    // Read back, the model is per mm again, with its unit: the same driven positions.
    const io::RigFile back = io::parse_rig_gltf(cm, "cm.glb");
    CHECK(back.model.weight_unit_mm == 10.0);
    for (Index t = 0; t < 2; ++t)
      CHECK((m.positions(take.weights.row(t)) - back.model.positions(take.weights.row(t))).cwiseAbs().maxCoeff() <= 1e-5);
    CHECK(io::format_rig_gltf(back.model, {}, true, &take, &back.info) == cm);
    // A unit that is no positive number is refused.
    m.weight_unit_mm = 0;
    CHECK_THROWS_WITH_AS(io::format_rig_gltf(m, {}), doctest::Contains("[optimark.rig.weight_unit]"), invalid_input);
    m.weight_unit_mm = 10;
    nlohmann::json text = nlohmann::json::parse(io::format_rig_gltf(m, {}, false));  // glTF JSON, buffers inline
    text["meshes"][0]["extras"]["optimark"]["weight_unit_mm"] = -1;
    CHECK_THROWS_WITH_AS(io::parse_rig_gltf(text.dump(), "bad.gltf"), doctest::Contains("[optimark.rig.malformed]"),
                         parse_error);
  }

  TEST_CASE("rig glTF: a fitted rig round trip, dense and sparse targets, and a take") {
    fixtures::Rng rng(5);
    RigSample s;
    const Index k = 4, v = 40, n = 30;
    s.x.resize(n, 3 * k);
    for (Index c = 0; c < 3 * k; ++c)
      for (Index t = 0; t < n; ++t) s.x(t, c) = rng.uniform() - 0.5;
    s.y = s.x * Eigen::MatrixXd::Random(3 * k, 3 * v);
    for (Index i = 0; i < k; ++i) s.markers.push_back("mk" + std::to_string(i));
    s.marker_rest = Eigen::MatrixXd::Zero(k, 3);
    s.rest = Eigen::MatrixXd::Random(v, 3) * 50;
    for (Index t = 0; t < n; ++t) s.frames.push_back(t);
    RigFitParameters p;
    p.max_markers = 1;  // each vertex one marker: every target sparse (about a quarter of the vertices)
    for (const char* model : {"linear", "sparse"}) {
      p.model = model;
      const DrivingModel m = fit_driving_model(s, p);
      io::RigAnimation take;
      for (Index t = 0; t < 3; ++t) take.times.push_back(double(t) / 30);
      take.weights = s.x.topRows(3);
      for (bool binary : {true, false}) {
        const std::string bytes = io::format_rig_gltf(m, {}, binary, &take);
        const io::RigFile back = io::parse_rig_gltf(bytes, "fitted");
        INFO(model << (binary ? " glb" : " gltf"));
        CHECK(back.animation_frames == 3);
        const Eigen::MatrixXd a = m.displacements(s.x), b = back.model.displacements(s.x);
        double worst = 0;
        for (Index i = 0; i < v; ++i)
          for (Index c = 0; c < 3; ++c)
            for (Index t = 0; t < n; ++t)
              worst = std::max(worst, std::abs((m.rest(i, c) + a(t, 3 * i + c)) - (back.model.rest(i, c) + b(t, 3 * i + c))));
        CHECK(worst <= 1e-4);  // float storage of mm-scale positions in metres
        const nlohmann::json j = binary ? glb_json(bytes) : nlohmann::json::parse(bytes);
        int sparse = 0;
        for (const auto& t : j["meshes"][0]["primitives"][0]["targets"])
          sparse += j["accessors"][t["POSITION"].get<int>()].contains("sparse") ? 1 : 0;
        CHECK(sparse == (std::string(model) == "sparse" ? 3 * k : 0));
        REQUIRE(j["animations"].size() == 1);
        const auto& out = j["accessors"][j["animations"][0]["samplers"][0]["output"].get<int>()];
        CHECK(out["count"] == 3 * 3 * k);
      }
    }
  }

  TEST_CASE("rig glTF: cut anywhere, or not a rig, is refused with its id") {
    const std::string glb = io::format_rig_gltf(hand_rig(), {MeshFace{{0, 1, 2}, {}, {}}});
    for (std::size_t cut = 0; cut < glb.size(); ++cut) {
      INFO("cut at " << cut << " of " << glb.size());
      try {
        io::parse_rig_gltf(glb.substr(0, cut), "cut.glb");
        CHECK_MESSAGE(false, "a cut rig was read");
      } catch (const invalid_input& e) {
        CHECK((e.id() == "rig.read" || e.id() == "rig.not_a_rig"));
      }
    }
    const std::string text = io::format_rig_gltf(hand_rig(), {}, false);
    for (std::size_t cut = 0; cut + 2 < text.size(); cut += 7) {
      INFO("cut at " << cut << " of " << text.size());
      try {
        io::parse_rig_gltf(text.substr(0, cut), "cut.gltf");
        CHECK_MESSAGE(false, "a cut rig was read");
      } catch (const invalid_input& e) {
        CHECK((e.id() == "rig.read" || e.id() == "rig.not_a_rig"));
      }
    }
    // A glTF that is not a rig: drive's baked animation.
    Mesh mesh;
    mesh.vertices = Eigen::MatrixXd::Zero(3, 3);
    mesh.vertices(1, 0) = 1;
    DrivenSequence seq;
    seq.frames = {0};
    seq.positions = {mesh.vertices};
    CHECK_THROWS_WITH_AS(io::parse_rig_gltf(io::format_gltf_animation(mesh, seq, true), "baked.glb"),
                         doctest::Contains("[optimark.rig.not_a_rig]"), parse_error);
    CHECK_THROWS_WITH_AS(io::parse_rig_gltf("frame,time,a_x\n", "take.csv"), doctest::Contains("[optimark.rig.not_a_rig]"),
                         parse_error);
    // A rig whose names disagree with its markers.
    std::string renamed = io::format_rig_gltf(hand_rig(), {}, false);
    const std::size_t at = renamed.find("\"a.y\"");
    REQUIRE(at != std::string::npos);
    renamed.replace(at, 5, "\"q.y\"");
    CHECK_THROWS_WITH_AS(io::parse_rig_gltf(renamed, "renamed.gltf"), doctest::Contains("[optimark.rig.malformed]"),
                         parse_error);
  }
}
