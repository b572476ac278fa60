// Tests of io/csv.hpp: the wide-CSV reader's accepted variants, its errors, and the round trip.
#include <optimark/io/csv.hpp>

#include <cmath>
#include <doctest/doctest.h>

#include "fixtures.hpp"
#include "test_support.hpp"

using optimark::io::parse_csv;

TEST_SUITE("csv") {
  TEST_CASE("header suffix variants - any case - any column order within a triple") {
    const std::string text =
        "Frame,Time,a_x,a_y,a_z,B.X,B.Y,B.Z,c:z,c:x,c:y,d X,d Y,d Z\n"
        "0,0,1,2,3,4,5,6,9,7,8,10,11,12\n"
        "1,0.01,1.5,2.5,3.5,4.5,5.5,6.5,9.5,7.5,8.5,10.5,11.5,12.5\n";
    const auto r = parse_csv(text, "t.csv");
    CHECK(r.warnings.empty());
    const auto& c = r.capture;
    REQUIRE(c.marker_names == std::vector<std::string>{"a", "B", "c", "d"});
    REQUIRE(c.frames() == 2);
    CHECK(c.point(0, 2) == Eigen::Vector3d(7, 8, 9));  // c's columns were z, x, y
    CHECK(c.point(1, 3) == Eigen::Vector3d(10.5, 11.5, 12.5));
    CHECK(c.frame_rate == doctest::Approx(100.0));      // from the time column
  }

  TEST_CASE("separators are detected: semicolon and tab") {
    for (const char* sep : {";", "\t"}) {
      std::string text = std::string("a_x") + sep + "a_y" + sep + "a_z\n1" + sep + "2" + sep + "3\n";
      const auto r = parse_csv(text, "t");
      REQUIRE(r.capture.markers() == 1);
      CHECK(r.capture.point(0, 0) == Eigen::Vector3d(1, 2, 3));
      CHECK(r.capture.frame_rate == 60.0);  // no time column: the default
    }
  }

  TEST_CASE("missing samples: empty - NaN - NA - short rows") {
    const auto r = parse_csv("a_x,a_y,a_z,b_x,b_y,b_z\n1,2,3,4,5,6\n,2,3,NaN,na,NA\n1,2,3\n\n7,8,9,1,2,3\n", "t");
    const auto& c = r.capture;
    REQUIRE(c.frames() == 4);  // the blank line is skipped
    CHECK(c.present(0, 0));
    CHECK_FALSE(c.present(1, 0));
    CHECK(std::isnan(c.positions(1, 0)));
    CHECK(c.positions(1, 1) == 2.0);
    CHECK_FALSE(c.present(1, 1));
    CHECK(c.present(2, 0));
    CHECK_FALSE(c.present(2, 1));  // short row: trailing cells missing
    CHECK(c.present(3, 1));
  }

  TEST_CASE("columns outside a complete triple are ignored and listed") {
    const auto r = parse_csv("a_x,a_y,a_z,label,b_x,b_y,q\n1,2,3,foo,4,5,6\n", "t");
    REQUIRE(r.capture.markers() == 1);
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0] == "ignored 4 column(s) that are not part of an x/y/z triple: 'label' 'q' 'b_x' 'b_y'");
  }

  TEST_CASE("quoted header cells and a UTF-8 byte order mark") {
    const auto r = parse_csv("\xEF\xBB\xBF\"lip,corner_x\",\"lip,corner_y\",\"lip,corner_z\"\n1,2,3\n", "t");
    REQUIRE(r.capture.markers() == 1);
    CHECK(r.capture.marker_names[0] == "lip,corner");
  }

  TEST_CASE("errors name file - line and what was expected") {
    CHECK_THROWS_WITH_AS(parse_csv("", "e.csv"), doctest::Contains("[optimark.csv.empty] e.csv, line 0: expected a header row"),
                         optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("frame,foo,bar\n1,2,3\n", "e.csv"),
                         doctest::Contains("[optimark.csv.no_markers] e.csv, line 1"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("a_x,a_y,a_z\n1,2,3\n1,zwei,3\n", "e.csv"),
                         doctest::Contains("e.csv, line 3: column 2 ('a_y'): expected a number, empty, NaN or NA, found 'zwei'"),
                         optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("a_x,a_y,a_z\n1,2,3,4\n", "e.csv"),
                         doctest::Contains("[optimark.csv.too_many_cells] e.csv, line 2"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("a_x,a_y,a_z,a_x\n1,2,3,4\n", "e.csv"),
                         doctest::Contains("[optimark.csv.duplicate_column]"), optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("a_x,a_y,a_z\n1,inf,3\n", "e.csv"), doctest::Contains("[optimark.csv.infinite]"),
                         optimark::parse_error);
    CHECK_THROWS_WITH_AS(parse_csv("time,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n", "e.csv"),
                         doctest::Contains("[optimark.csv.time_not_increasing] e.csv, line 3"), optimark::parse_error);
    CHECK_THROWS_AS(optimark::io::read_csv(optimark_test::temp_path("absent.csv").string()), optimark::io_error);
  }

  TEST_CASE("write then read is exact - gaps included") {
    auto c = fixtures::random_capture(5, 40, 77);
    c.positions(3, 4) = c.positions(3, 3) = c.positions(3, 5) = std::numeric_limits<double>::quiet_NaN();
    c.positions(0, 0) = 0.1 + 0.2;  // needs all 17 digits
    c.frame_rate = 120;
    const auto path = optimark_test::temp_path("round.csv").string();
    optimark::io::write_csv(path, c);
    const auto back = optimark::io::read_csv(path).capture;
    CHECK(back.marker_names == c.marker_names);
    CHECK(back.frame_rate == doctest::Approx(120.0));
    REQUIRE(back.positions.rows() == c.positions.rows());
    for (optimark::Index t = 0; t < c.frames(); ++t)
      for (optimark::Index k = 0; k < c.positions.cols(); ++k) {
        if (std::isnan(c.positions(t, k))) CHECK(std::isnan(back.positions(t, k)));
        else CHECK(back.positions(t, k) == c.positions(t, k));
      }
  }
}
