// The sheet report's start: the frame axis taken for `dir`, its angle, and the warning (in the report
// and through the callbacks) when `dir` lies about as close to two axes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

const std::filesystem::path kCube = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models" / "cube.geo";

TEST(SheetReport, GivesTheAxisTakenAndWarnsBetweenTwoAxes) {
  std::vector<std::string> warnings;
  SessionOptions options;
  options.callbacks.log = [&](LogLevel level, const std::string& text) {
    if (level == LogLevel::warning) warnings.push_back(text);
  };
  Session session(options);
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", kCube.string()}, {"tets", 3000}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}}, ".").ok());
  const double a = 47 * std::numbers::pi / 180;
  ASSERT_TRUE(session.execute(json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {std::cos(a), std::sin(a), 0}}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 0.1, 1}}}, ".").ok());
  const json sheets = session.report().at("sheets");
  // The cube's field is the identity up to noise: 47 degrees from x is 43 from y, and y is taken.
  const json& between = sheets[0];
  const std::vector<double> axis = between.at("start").at("axis").get<std::vector<double>>();
  EXPECT_GT(std::abs(axis[1]), 0.99);
  EXPECT_NEAR(between.at("start").at("angle_deg").get<double>(), 43.0, 1.0);
  EXPECT_NEAR(between.at("start").at("next_angle_deg").get<double>(), 47.0, 1.0);
  EXPECT_EQ(between.at("start").at("axis"), between.at("start").at("normal"));
  ASSERT_EQ(between.at("warnings").size(), 1u);
  EXPECT_NE(between.at("warnings")[0].get<std::string>().find("between two frame axes"), std::string::npos);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("sheet 1: ", 0), 0u) << warnings[0];
  // Near z: no warning, the angle (5.7 degrees) given.
  const json& clear = sheets[1];
  EXPECT_GT(std::abs(clear.at("start").at("axis")[2].get<double>()), 0.99);
  EXPECT_NEAR(clear.at("start").at("angle_deg").get<double>(), 5.7, 1.0);
  EXPECT_TRUE(clear.at("warnings").empty());
}

}  // namespace
