// `scan` and `sheet`'s `snap` through the session, on the HexMe cylinder (r 10, axis z) at 30k tets:
// four valence-3 lines run along the axis at r ~8, so a diagonal sheet through the axis closes in a
// window around it and stops where its offset reaches the lines.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

class Scan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    session_ = std::make_unique<Session>();
    for (const json& cmd : {json{{"cmd", "load"}, {"path", DUALBLOCK_SHARED_DIR "/models/hexme/s15o_cylinder.stp"}, {"tets", 30000}},
                            json{{"cmd", "frame"}}}) {
      const Status s = session_->execute(cmd, ".");
      ASSERT_TRUE(s.ok()) << s.error().message;
    }
  }
  static void TearDownTestSuite() { session_.reset(); }
  void SetUp() override { ASSERT_NE(session_->frames(), nullptr); }
  static Status run(const json& command) { return session_->execute(command, "."); }
  static std::unique_ptr<Session> session_;
};
std::unique_ptr<Session> Scan::session_;

const json kPick = {0.3, 0.2, 15.2};

TEST_F(Scan, TracesThePickAtEveryOffsetAlongItsAxis) {
  ASSERT_TRUE(run({{"cmd", "scan"}, {"at", kPick}, {"dir", {1, 1, 0}}, {"range", 9}, {"step", 0.5}}).ok());
  const json scan = session_->report().at("scans").back();
  const json& offsets = scan.at("offsets");
  ASSERT_EQ(offsets.size(), 37u);  // -9, -8.5, ..., 9
  const auto axis = scan.at("axis").get<std::vector<double>>();
  EXPECT_NEAR(std::hypot(axis[0], axis[1], axis[2]), 1.0, 1e-9);
  EXPECT_LT(std::abs(axis[2]), 1e-3);  // the sheet through the axis: its normal is horizontal
  std::size_t closed = 0, stopped_by_lines = 0;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    const json& e = offsets[i];
    const double o = -9 + 0.5 * static_cast<double>(i);
    EXPECT_DOUBLE_EQ(e.at("offset").get<double>(), o);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e.at("at")[k].get<double>(), kPick[k].get<double>() + o * axis[k], 1e-12);
    ASSERT_NE(e.at("status"), "none") << e.dump();  // every offset point lies in the part, off the lines
    if (e.at("status") == "closed") {
      ++closed;
      EXPECT_TRUE(e.at("stops").empty());
      continue;
    }
    bool by_line = false;
    for (const json& stop : e.at("stops")) {
      if (stop.at("reason") != "singular_line") continue;
      by_line = true;
      EXPECT_LT(stop.at("line").get<std::size_t>(), 4u);
      // Where: on one of the four lines, r 5.5-9 (tau 16 draws them in from r ~8 at tau 1).
      const double r = std::hypot(stop.at("at")[0].get<double>(), stop.at("at")[1].get<double>());
      EXPECT_GT(r, 5.5) << stop.dump();
      EXPECT_LT(r, 9.5) << stop.dump();
    }
    stopped_by_lines += by_line;
  }
  // The pick closes, and so does a window round it; offsets near +-5 (where the plane reaches the
  // lines) stop on them.
  const json& zero = offsets[18];
  EXPECT_EQ(zero.at("status"), "closed");
  EXPECT_DOUBLE_EQ(scan.at("nearest_closed").get<double>(), 0.0);
  EXPECT_EQ(offsets[18 - 4].at("status"), "closed");
  EXPECT_EQ(offsets[18 + 4].at("status"), "closed");
  for (int i : {18 - 12, 18 + 12}) EXPECT_EQ(offsets[i].at("status"), "stopped") << offsets[i].dump();
  EXPECT_EQ(scan.at("closed").get<std::size_t>(), closed);
  EXPECT_GE(stopped_by_lines, 10u);
  EXPECT_EQ(closed + stopped_by_lines, 37u);

  // The pick's own entry is the sheet a `sheet` command gives there.
  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", kPick}, {"dir", {1, 1, 0}}}).ok());
  const json sheet = session_->report().at("sheets").back();
  EXPECT_EQ(sheet.at("tets"), zero.at("tets"));
  EXPECT_EQ(sheet.at("bbox"), zero.at("bbox"));
  EXPECT_FALSE(sheet.contains("snap"));
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());  // the sheet; the scan stays in the report
  EXPECT_TRUE(session_->report().at("sheets").empty());
}

TEST_F(Scan, SnapTakesTheNearestClosingOffset) {
  const json pick = {4.2, 4.0, 15.2};  // between the lines at x ~8 and y ~8: the sheet there stops
  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", pick}, {"dir", {1, 1, 0}}}).ok());
  EXPECT_EQ(session_->report().at("sheets").back().at("status"), "stopped");
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());

  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", pick}, {"dir", {1, 1, 0}}, {"snap", 3}}).ok());
  const json snapped = session_->report().at("sheets").back();
  EXPECT_EQ(snapped.at("status"), "closed");
  const json& snap = snapped.at("snap");
  EXPECT_DOUBLE_EQ(snap.at("radius").get<double>(), 3.0);
  EXPECT_EQ(snap.at("picked"), pick);
  const double offset = snap.at("offset").get<double>(), step = snap.at("step").get<double>();
  EXPECT_GT(step, 0.0);
  EXPECT_NE(offset, 0.0);
  EXPECT_LE(std::abs(offset), 3.0);
  // Tried 0, +s, -s, ... up to the one taken.
  const double k = std::abs(offset) / step;
  EXPECT_NEAR(k, std::round(k), 1e-9);
  EXPECT_EQ(snap.at("tried").get<std::size_t>(), static_cast<std::size_t>(2 * std::round(k) + (offset < 0 ? 1 : 0)));
  // The sheet starts at the snapped point, along the pick's axis: a plain pick there is the same sheet.
  const json start = snapped.at("start");
  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", start.at("at")}, {"dir", start.at("dir")}}).ok());
  const json plain = session_->report().at("sheets").back();
  EXPECT_EQ(plain.at("status"), "closed");
  EXPECT_EQ(plain.at("tets"), snapped.at("tets"));
  EXPECT_EQ(plain.at("bbox"), snapped.at("bbox"));
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());

  // Too small a radius: the pick's own sheet, stopped, and a warning.
  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", pick}, {"dir", {1, 1, 0}}, {"snap", 0.1}}).ok());
  const json kept = session_->report().at("sheets").back();
  EXPECT_EQ(kept.at("status"), "stopped");
  EXPECT_TRUE(kept.at("snap").at("offset").is_null());
  ASSERT_FALSE(kept.at("warnings").empty());
  EXPECT_NE(kept.at("warnings").back().get<std::string>().find("no offset within 0.1"), std::string::npos);
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());
}

// The report of a pick names the frame's three axes there with their angles to x, y and z; the frame
// report names the tau used and the spurious features (none on the cylinder: four long lines).
TEST_F(Scan, APickReportsTheFrameAxesAndTheFieldItsTau) {
  ASSERT_TRUE(run({{"cmd", "sheet"}, {"at", kPick}, {"dir", {0, 0, 1}}}).ok());
  const json r = session_->report();
  const json& axes = r.at("sheets").back().at("start").at("axes");
  ASSERT_EQ(axes.size(), 3u);
  const json& taken = r.at("sheets").back().at("start").at("axis");
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(axes[0].at("axis")[k].get<double>(), taken[k].get<double>());
  EXPECT_EQ(axes[0].at("nearest"), "+z");  // the axis along the cylinder's, signed towards dir
  for (const json& a : axes) {
    const auto v = a.at("axis").get<std::vector<double>>();
    EXPECT_NEAR(std::hypot(v[0], v[1], v[2]), 1.0, 1e-9);
    const auto angles = a.at("angles_deg").get<std::vector<double>>();
    ASSERT_EQ(angles.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::cos(angles[k] * 3.14159265358979323846 / 180), std::abs(v[k]), 1e-9);
    const std::string nearest = a.at("nearest");
    const int k = nearest[1] - 'x';
    EXPECT_EQ(nearest[0] == '-', v[k] < 0);
    for (int j = 0; j < 3; ++j) EXPECT_LE(angles[k], angles[j]);
  }
  // The other two axes lie across the cylinder's (within a few degrees of horizontal).
  for (int i : {1, 2}) EXPECT_GT(axes[i].at("angles_deg")[2].get<double>(), 85.0);
  ASSERT_TRUE(run({{"cmd", "undo"}}).ok());
  EXPECT_DOUBLE_EQ(r.at("frame").at("tau").get<double>(), 16.0);  // the default
  EXPECT_EQ(r.at("singularity").at("lines_spurious"), 0);
  EXPECT_EQ(r.at("singularity").at("points_spurious"), 0);
  for (const json& line : r.at("singularity").at("line_list")) {
    EXPECT_EQ(line.at("spurious"), false);
    EXPECT_GT(line.at("length").get<double>(), 3 * line.at("edge_length").get<double>());
  }
}

TEST_F(Scan, BadScansNameWhatIsWrong) {
  const Status many = run({{"cmd", "scan"}, {"at", kPick}, {"dir", {1, 1, 0}}, {"range", 9}, {"step", 0.01}});
  ASSERT_FALSE(many.ok());
  EXPECT_NE(many.error().message.find("would trace 1801 offsets"), std::string::npos) << many.error().message;
  const Status outside = run({{"cmd", "scan"}, {"at", {20, 0, 15}}, {"dir", {1, 1, 0}}, {"range", 1}});
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.error().message.find("outside the part"), std::string::npos) << outside.error().message;
  const Status missing = run({{"cmd", "scan"}, {"at", kPick}, {"dir", {1, 1, 0}}});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing field 'range'"), std::string::npos) << missing.error().message;
  Session empty;
  const Status no_model = empty.execute({{"cmd", "scan"}, {"at", kPick}, {"dir", {1, 0, 0}}, {"range", 1}}, ".");
  ASSERT_FALSE(no_model.ok());
  EXPECT_NE(no_model.error().message.find("no model is loaded"), std::string::npos);
}

}  // namespace
