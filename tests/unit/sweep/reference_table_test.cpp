// studies/reference_table: the printed precision of transcribed cells
// (half_unit), and the shipped agreement files naming only columns that
// the paper's tables have.
#include "partflow/studies/reference_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace partflow {
namespace {

ReferenceTable table_of(const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("partflow_reference_" + std::to_string(::getpid()));
  { std::ofstream(path) << text; }
  ReferenceTable t = read_reference_table(path.string());
  std::filesystem::remove(path);
  return t;
}

TEST(ReferenceTable, HalfUnitOfTheLastPrintedDigit) {
  const ReferenceTable t =
      table_of("# comment\nB,C,x\n0.01,0.5,0.06\n0.01,0.6,2325\n0.01,0.7,1.25e3\n0.01,0.8,26.55\n");
  EXPECT_DOUBLE_EQ(t.half_unit(0, "x"), 0.005);
  EXPECT_DOUBLE_EQ(t.half_unit(1, "x"), 0.5);
  EXPECT_DOUBLE_EQ(t.half_unit(2, "x"), 5.0);
  EXPECT_DOUBLE_EQ(t.half_unit(3, "x"), 0.005);
  EXPECT_DOUBLE_EQ(t.half_unit(0, "C"), 0.05);
}

TEST(ReferenceTable, TextCellIsRefusedAsANumber) {
  const ReferenceTable t = table_of("B,C,class\n0.01,0.5,tight\n");
  EXPECT_THROW(t.half_unit(0, "class"), std::runtime_error);
  EXPECT_EQ(t.text(0, "class"), "tight");
}

TEST(ReferenceTable, ShippedQuantityBandsNameColumnsOfTheTables) {
  const std::string dir = std::string(PARTFLOW_SOURCE_DIR) + "/data/reference/";
  const ReferenceTable paper = read_reference_table(dir + "babic1990_tables.csv");
  const ReferenceTable bands = read_reference_table(dir + "babic1990_quantity_bands.csv");
  ASSERT_GT(bands.size(), 0u);
  for (std::size_t r = 0; r < bands.size(); ++r) {
    const std::string& q = bands.text(r, "quantity");
    EXPECT_NE(std::find(paper.columns.begin(), paper.columns.end(), q), paper.columns.end()) << q;
    const double band = bands.at(r, "band");
    EXPECT_TRUE(std::isnan(band) ? !bands.text(r, "reason").empty() : band > 0.0 && band < 0.2) << q;
  }
}

}  // namespace
}  // namespace partflow
