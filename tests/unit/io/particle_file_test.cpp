// io/particle_file, CSV: columns by header name in any order, and every bad
// cell a ConfigError naming the source, the line, the column and the value.
#include "partflow/io/particle_file.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/io/config.hpp"

namespace partflow {
namespace {

template <int Dim>
ParticleFile<Dim> parse(const std::string& text) {
  std::istringstream in(text);
  return read_particle_csv<Dim>(in, "start.csv");
}

/// The message of the ConfigError that parsing `text` throws ("" if none).
template <int Dim>
std::string error_of(const std::string& text) {
  try {
    parse<Dim>(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& message, std::initializer_list<const char*> parts) {
  EXPECT_FALSE(message.empty()) << "no ConfigError";
  for (const char* p : parts) EXPECT_NE(message.find(p), std::string::npos) << "\"" << p << "\" not in: " << message;
}

TEST(IoParticleFile, ReadsColumnsByNameInAnyOrder) {
  // Extra columns are ignored; spaces, CRLF line ends and blank lines are fine.
  const auto f = parse<2>(" diameter , wz,vy,vx,y,x,tag\r\n1.5,0.25,-1,2,3,4,7\r\n\r\n0.5, -0.125 ,1e-3,0,1,2.5,8\n");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.position[0], (Vec<2>{{4.0, 3.0}}));
  EXPECT_EQ(f.velocity[0], (Vec<2>{{2.0, -1.0}}));
  EXPECT_EQ(f.angular_velocity[1][0], -0.125);
  EXPECT_EQ(f.velocity[1][1], 1e-3);
  EXPECT_EQ(f.diameter, (std::vector<double>{1.5, 0.5}));
  EXPECT_FALSE(f.box) << "a CSV holds no cell";
  const auto g = parse<3>("x,y,z,vx,vy,vz,wx,wy,wz,diameter\n1,2,3,4,5,6,7,8,9,1\n0,0,0,0,0,0,0,0,0,2\n");
  EXPECT_EQ(g.position[0], (Vec<3>{{1.0, 2.0, 3.0}}));
  EXPECT_EQ(g.angular_velocity[0], (Spin<3>{{7.0, 8.0, 9.0}}));
}

TEST(IoParticleFile, BadCellsNameFileLineColumnAndValue) {
  const std::string header = "x,y,vx,vy,wz,diameter\n";
  const std::string good = "1,1,0,0,0,1\n";
  expect_contains(error_of<2>(header + good + "1,1,abc,0,0,1\n"), {"start.csv:3:", "column \"vx\"", "\"abc\""});
  // Trailing characters and non-finite values are not numbers.
  expect_contains(error_of<2>(header + "1,1.5x,0,0,0,1\n" + good), {"start.csv:2:", "column \"y\"", "\"1.5x\""});
  expect_contains(error_of<2>(header + good + "\n1,1,0,0,nan,1\n"), {"start.csv:4:", "column \"wz\"", "\"nan\""});
  expect_contains(error_of<2>(header + good + "1,1,0,0,0,1,inf\n"), {"start.csv:3:", "column 7", "\"inf\""});
  expect_contains(error_of<2>(header + good + "1,1,0,0,0,0\n"),
                  {"start.csv:3:", "column \"diameter\"", "\"0\"", "> 0"});
  expect_contains(error_of<2>(header + good + "1,1,0\n"), {"start.csv:3:", "3 values, header has 6"});
  expect_contains(error_of<2>(header + good), {"start.csv", "at least 2 particles, found 1"});
  expect_contains(error_of<2>(""), {"start.csv", "empty file"});
  expect_contains(error_of<3>(header + good + good), {"start.csv", "no column \"z\""});
  EXPECT_EQ(error_of<2>(header + good + good), "");
}

TEST(IoParticleFile, MissingFileIsAConfigErrorNamingIt) {
  try {
    read_particle_csv<2>("/nonexistent/start.csv");
    FAIL() << "read a missing file";
  } catch (const ConfigError& e) {
    expect_contains(e.what(), {"/nonexistent/start.csv", "cannot open"});
  }
}

TEST(IoParticleFile, PositionFarOutsideTheCellIsRefusedNotWrappedForever) {
  // Found by fuzz/particle_csv_fuzzer: wrapping y = 1e300 one cell length at a time never ended.
  const auto f = parse<2>("x,y,vx,vy,wz,diameter\n1.0,1e300,0,0,0,1.0\n3.0,1.0,0,0,0,1.0\n");
  const LeesEdwardsBox<2> box(Vec<2>{10.0, 10.0}, 1.0);
  std::string message;
  try {
    to_particle_data<2>(f, 1.0, box);
  } catch (const ConfigError& e) {
    message = e.what();
  }
  expect_contains(message, {"run.initial_file", "particle 0", "y = 1e+300", "1000 cell lengths"});
  // A few cells out (unwrapped positions of another code) is wrapped into the cell.
  const auto g = parse<2>("x,y,vx,vy,wz,diameter\n1.0,-35.0,0,0,0,1.0\n3.0,1.0,0,0,0,1.0\n");
  const ParticleData<2> p = to_particle_data<2>(g, 1.0, box);
  EXPECT_GE(p.position[0][1], 0.0);
  EXPECT_LT(p.position[0][1], 10.0);
}

}  // namespace
}  // namespace partflow
