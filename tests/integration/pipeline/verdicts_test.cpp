// The verdicts are true where users work (issue 14): `check` valid means `blocks` builds, conforming
// blocks give a hex mesh that covers the part, and what cannot be blocked is refused with a located
// reason. Journals on shared models and .geo parts of tests/data, at several tet counts, with VTK's
// Verdict as the independent checker of the hex meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <set>

#include "dualblock/session/session.h"
#include "support/external_tools.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::TempDir;
using nlohmann::json;

namespace {

const std::filesystem::path kE2e = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e";
const std::filesystem::path kModels = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models";

// The commands of a journal up to (not including) its first hex or export, with the load's tet count
// replaced when given.
std::vector<json> journal_commands(const std::filesystem::path& journal, std::optional<std::size_t> tets = {}) {
  std::ifstream in(journal);
  std::vector<json> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    json c = json::parse(line);
    if (c.at("cmd") == "hex" || c.at("cmd") == "export") break;
    if (c.at("cmd") == "load" && tets) c["tets"] = *tets;
    out.push_back(c);
  }
  return out;
}

void run_all(Session& session, const std::vector<json>& commands, const std::filesystem::path& dir) {
  for (const json& c : commands) {
    const Status s = session.execute(c, dir);
    ASSERT_TRUE(s.ok()) << c.dump() << ": " << s.error().message;
  }
}

struct Verdict {
  std::size_t hexahedra = 0, inverted = 0;
  double min_sj = 0, volume = 0;
};

// The hex mesh exported to VTU and measured by VTK's Verdict.
Verdict verdict_of(Session& session, const TempDir& dir) {
  Verdict v;
  const auto vtu = dir.path() / "part.vtu";
  const Status s = session.execute({{"cmd", "export"}, {"path", vtu.string()}}, dir.path());
  EXPECT_TRUE(s.ok()) << s.error().message;
  const auto script = dir.write("verdict.py", dualblock::testing::kVtkVerdictSummary);
  const auto r = dualblock::testing::run_command("/usr/bin/python3 " + script.string() + " " + vtu.string());
  EXPECT_EQ(r.status, 0) << "python3-vtk9 is needed (scripts/setup installs it): " << r.output;
  if (r.status != 0) return v;
  const auto keys = dualblock::testing::parse_keys(r.output);
  v.hexahedra = std::stoul(keys.at("hexahedra"));
  v.inverted = std::stoul(keys.at("inverted"));
  v.min_sj = std::stod(keys.at("min_sj"));
  v.volume = std::stod(keys.at("volume"));
  return v;
}

// `hex` with `fields`, then the report's hex verdict checked against Verdict's: the same hexes, the
// same volume, the same inverted count; with `expect_covering`, covering the part within 1% once chord
// slivers are put back.
json hex_and_verdict(Session& session, const json& fields, const TempDir& dir, Verdict& verdict,
                     bool expect_covering = true) {
  json cmd = fields;
  cmd["cmd"] = "hex";
  const Status s = session.execute(cmd, dir.path());
  EXPECT_TRUE(s.ok()) << cmd.dump() << ": " << s.error().message;
  const json h = session.report().at("hex");
  verdict = verdict_of(session, dir);
  EXPECT_EQ(verdict.hexahedra, h.at("cells").get<std::size_t>());
  // Verdict splits a hex with warped faces otherwise: the two volumes agree to the warp (larger where
  // the optimiser untangled a mesh whose blocks cut across the part's features: NOT covering).
  const double warp = h.at("covering").get<bool>() ? 3e-3 : 1e-2;
  EXPECT_NEAR(verdict.volume, h.at("volume").get<double>(), warp * std::abs(verdict.volume));
  EXPECT_EQ(verdict.inverted, h.at("inverted").get<std::size_t>());
  // Folded hexes cancel each other's volume: no coverage verdict with inverted hexes.
  const bool covering = std::abs(h.at("volume_ratio").get<double>() - 1.0) <= 0.01 && verdict.inverted == 0;
  EXPECT_EQ(h.at("covering").get<bool>(), covering);
  EXPECT_EQ(h.at("problems").empty(), covering);
  if (expect_covering) EXPECT_TRUE(covering) << h.at("problems").dump();
  return h;
}

// After `check`: valid means `blocks` succeeds; invalid means every violation is located and named.
// Returns whether blocks were built.
bool check_and_blocks_agree(Session& session, const std::filesystem::path& dir) {
  EXPECT_TRUE(session.execute({{"cmd", "check"}}, dir).ok());
  const json validity = session.report().at("validity");
  const Status blocks = session.execute({{"cmd", "blocks"}}, dir);
  if (validity.at("valid").get<bool>()) {
    EXPECT_TRUE(blocks.ok()) << "check said valid, blocks refused: " << blocks.error().message;
    return blocks.ok();
  }
  EXPECT_FALSE(blocks.ok());
  for (const json& v : validity.at("violations")) {
    EXPECT_FALSE(v.at("message").get<std::string>().empty());
    EXPECT_EQ(v.at("at").size(), 3u);
    EXPECT_TRUE(v.at("rule").get<int>() >= 1 && v.at("rule").get<int>() <= 11) << v.dump();
  }
  return false;
}

TEST(Verdicts, RoundedCubeOGridBuildsAtThreeTetCounts) {
  // No sharp curve at all: the outer zones' nodes go on the rounded corners (they once went on the
  // flat face nearest their centre and the blocks left gaps).
  for (std::size_t tets : {15000u, 30000u, 60000u}) {
    SCOPED_TRACE("tets " + std::to_string(tets));
    TempDir dir;
    Session session;
    run_all(session, journal_commands(kE2e / "rounded_cube_ogrid.jsonl", tets), kE2e);
    const json r = session.report();
    EXPECT_EQ(r.at("validity").at("valid"), true);
    EXPECT_EQ(r.at("validity").at("dual_zones"), 16);
    EXPECT_EQ(r.at("validity").at("dual_nodes"), 7);
    const json& b = r.at("blocks");
    EXPECT_EQ(b.at("count"), 7);
    EXPECT_EQ(b.at("conforming"), true) << b.at("problems").dump();
    std::size_t on_rounds = 0;  // the outer nodes: on a round corner patch, within 1 of a cube corner
    for (const json& n : b.at("node_list")) {
      const auto p = n.at("at").get<std::vector<double>>();
      double d = 0;
      for (double x : p) d += std::pow(std::min(x, 10 - x), 2);
      if (n.at("on") == "surface" && std::sqrt(d) < 1.0) ++on_rounds;
    }
    EXPECT_EQ(on_rounds, 8u);
    Verdict v;
    const json h = hex_and_verdict(session, {{"cells", 8}}, dir, v);
    EXPECT_EQ(v.hexahedra, 7u * 512u);
    EXPECT_EQ(v.inverted, 0u);
    EXPECT_GT(v.min_sj, 0.3);
  }
}

TEST(Verdicts, PlaneSheetsCrossingObliquelyAgree) {
  // x 0.5, z 0.5 and a vertical plane at angle a to x 0.5 through the cube's centre. Oblique crossings
  // break the band of triple tets into several clusters: still one crossing (no rule 9 or 10). Below
  // the crossing-angle limit check refuses, naming the two sheets. At 90 deg: one block.
  for (double deg : {8.0, 20.0, 30.0, 60.0, 75.0, 90.0}) {
    SCOPED_TRACE("angle " + std::to_string(deg));
    Session session;
    const double a = deg * std::acos(-1.0) / 180;
    run_all(session,
            {{{"cmd", "load"}, {"path", "cube.geo"}, {"tets", 20000}},
             {{"cmd", "frame"}},
             {{"cmd", "plane_sheet"}, {"at", {0.5, 0.5, 0.5}}, {"normal", {1, 0, 0}}},
             {{"cmd", "plane_sheet"}, {"at", {0.5, 0.5, 0.5}}, {"normal", {std::cos(a), std::sin(a), 0}}},
             {{"cmd", "plane_sheet"}, {"at", {0.5, 0.5, 0.5}}, {"normal", {0, 0, 1}}}},
            kModels);
    const bool built = check_and_blocks_agree(session, kModels);
    const json r = session.report();
    std::set<int> rules;
    for (const json& v : r.at("validity").at("violations")) rules.insert(v.at("rule").get<int>());
    EXPECT_GE(r.at("validity").at("dual_nodes").get<int>(), 1);
    if (deg < 12) {
      ASSERT_FALSE(built);
      EXPECT_TRUE(rules.count(9));
      bool named = false;
      for (const json& v : r.at("validity").at("violations"))
        named = named || v.at("message").get<std::string>().find("sheets 1 and 2 cross at") != std::string::npos;
      EXPECT_TRUE(named);
      continue;
    }
    EXPECT_FALSE(rules.count(9) || rules.count(10)) << r.at("validity").at("violations").dump();
    if (deg == 90.0) {
      ASSERT_TRUE(built);
      EXPECT_EQ(r.at("blocks").at("count"), 1);
      EXPECT_EQ(r.at("validity").at("dual_zones"), 8);
    }
  }
}

TEST(Verdicts, ZonesNoBlockReachesAreRefusedWithTheirPlace) {
  // A tube quartered by y 0 and z 0 and cut by x 10 (and x 22 in the base plate, where they make a
  // block): the three planes cross on the axis inside the bore, so no block reaches the quarters of
  // the tube before x 10. They used to pass as a silent
  // success (the hex mesh left them out); check names each with its tets and a point inside it.
  Session session;
  run_all(session,
          {{{"cmd", "load"}, {"path", "clevis_tube.geo"}, {"tets", 30000}},
           {{"cmd", "frame"}},
           {{"cmd", "sheet"}, {"at", {10, 0.1, 4.5}}, {"dir", {1, 0, 0}}},
           {{"cmd", "sheet"}, {"at", {10, 0.1, 4.5}}, {"dir", {0, 1, 0}}},
           {{"cmd", "sheet"}, {"at", {10, 4.5, 0.1}}, {"dir", {0, 0, 1}}},
           {{"cmd", "sheet"}, {"at", {22, 0.1, 4.5}}, {"dir", {1, 0, 0}}}},
          kModels);
  EXPECT_FALSE(check_and_blocks_agree(session, kModels));
  std::size_t quarters = 0;
  const json report = session.report();
  for (const json& v : report.at("validity").at("violations")) {
    if (v.at("rule") != 11) continue;
    const auto at = v.at("at").get<std::vector<double>>();
    const double r = std::hypot(at[1], at[2]);
    ASSERT_EQ(v.at("zones").size(), 1u);
    EXPECT_NE(v.at("message").get<std::string>().find("is a corner of no block"), std::string::npos);
    if (at[0] < 10 && r > 3 && r < 6) ++quarters;
  }
  EXPECT_EQ(quarters, 4u) << report.at("validity").at("violations").dump();
}

TEST(Verdicts, NotchBoxPicksAgreeAtTwoTetCounts) {
  // A box with a cylindrical notch across its top (tests/data/models/notch_box.geo), blocked the way a
  // user tries it: several pick sets, two tet counts. Whatever the structure, check and blocks agree,
  // and the hex verdicts (inverted, covering) are Verdict's. (Blocks whose face follows the notch round
  // by 90 degrees can still fold in the transfinite interior: then `hex` says NOT covering, with the
  // inverted count.)
  const std::vector<std::vector<json>> pick_sets = {
      // x 3, x 17, y 5, z 3 and the notch's boundary sheet: the notch's side zones hold two corners each.
      {{{"cmd", "sheet"}, {"at", {3, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {17, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 5, 5}}, {"dir", {0, 1, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 5, 3}}, {"dir", {0, 0, 1}}},
       {{"cmd", "boundary_sheet"}, {"at", {10, 5, 6}}}},
      // ... and x 10 under the notch.
      {{{"cmd", "sheet"}, {"at", {3, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {17, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 5, 5}}, {"dir", {0, 1, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 5, 3}}, {"dir", {0, 0, 1}}},
       {{"cmd", "boundary_sheet"}, {"at", {10, 5, 6}}},
       {{"cmd", "sheet"}, {"at", {10, 5, 3}}, {"dir", {1, 0, 0}}}},
      // Sheets beside the notch's edges and a second y sheet.
      {{{"cmd", "sheet"}, {"at", {4.5, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {15.5, 5, 5}}, {"dir", {1, 0, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 3, 5}}, {"dir", {0, 1, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 7, 5}}, {"dir", {0, 1, 0}}},
       {{"cmd", "sheet"}, {"at", {3, 5, 3}}, {"dir", {0, 0, 1}}},
       {{"cmd", "sheet"}, {"at", {10, 5, 3}}, {"dir", {1, 0, 0}}}},
      // Oblique plane sheets through the notch.
      {{{"cmd", "plane_sheet"}, {"at", {10, 5, 4}}, {"normal", {1, 0.3, 0}}},
       {{"cmd", "plane_sheet"}, {"at", {10, 5, 4}}, {"normal", {0, 1, 0.2}}},
       {{"cmd", "plane_sheet"}, {"at", {10, 5, 3}}, {"normal", {0, 0, 1}}}}};
  std::size_t built = 0, refused = 0;
  for (std::size_t tets : {20000u, 40000u}) {
    Session session;
    run_all(session, {{{"cmd", "load"}, {"path", "notch_box.geo"}, {"tets", tets}}, {{"cmd", "frame"}}}, kModels);
    for (std::size_t k = 0; k < pick_sets.size(); ++k) {
      SCOPED_TRACE("tets " + std::to_string(tets) + ", pick set " + std::to_string(k));
      std::vector<json> commands = pick_sets[k];
      run_all(session, commands, kModels);
      if (check_and_blocks_agree(session, kModels)) {
        ++built;
        const json b = session.report().at("blocks");
        if (b.at("conforming").get<bool>()) {
          TempDir dir;
          Verdict v;
          hex_and_verdict(session, {{"cells", 4}}, dir, v, false);
        } else {
          EXPECT_FALSE(session.execute({{"cmd", "hex"}, {"cells", 4}}, kModels).ok());
          for (const json& problem : b.at("problems")) EXPECT_NE(problem.get<std::string>().find(" at ("), std::string::npos);
        }
      } else {
        ++refused;
      }
      for (std::size_t i = 0; i < commands.size(); ++i) {
        const std::uint32_t id = session.sheets().back().id;
        ASSERT_TRUE(session.execute({{"cmd", "remove_sheet"}, {"id", id}}, kModels).ok());
      }
    }
  }
  EXPECT_GT(built + refused, 0u);
}

TEST(Verdicts, BridgeArchBlocksAreCheckedAgainstTheOpening) {
  // MAMBO-like bridge (hexme s09o): a deck over an arch. With an arch layer and only the x 5 sheet
  // across it, two corners of one block are 2e-9 apart (degenerate, not conforming); with radial plane
  // sheets instead, two blocks span the arch opening from foot to crown (their centres lie in the
  // opening: not conforming). Both once passed as conforming and gave folded hexes with "covering"
  // true. With radial field sheets and x 5: 8 conforming blocks, a covering mesh without inverted hexes.
  const auto model = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "hexme" / "s09o_bridge.step";
  ASSERT_TRUE(std::filesystem::exists(model)) << model;
  const std::vector<json> common = {{{"cmd", "load"}, {"path", model.string()}, {"tets", 30000}},
                                    {{"cmd", "frame"}},
                                    {{"cmd", "sheet"}, {"at", {5, 2.5, 4}}, {"dir", {0, 1, 0}}},
                                    {{"cmd", "boundary_sheet"}, {"at", {5, 2.5, 2.5}}},
                                    {{"cmd", "sheet"}, {"at", {1.25, 2.5, 1}}, {"dir", {1, 0, 0}}},
                                    {{"cmd", "sheet"}, {"at", {8.75, 2.5, 1}}, {"dir", {1, 0, 0}}},
                                    {{"cmd", "sheet"}, {"at", {5, 2.5, 4}}, {"dir", {0, 0, 1}}}};
  Session session;
  run_all(session, common, kModels);
  const std::uint32_t last = session.sheets().back().id;
  auto problems_after = [&](const std::vector<json>& extra) {
    run_all(session, extra, kModels);
    EXPECT_TRUE(check_and_blocks_agree(session, kModels));
    const json b = session.report().at("blocks");
    EXPECT_FALSE(session.execute({{"cmd", "hex"}}, kModels).ok());
    while (session.sheets().back().id > last)
      EXPECT_TRUE(session.execute({{"cmd", "remove_sheet"}, {"id", session.sheets().back().id}}, kModels).ok());
    return b;
  };
  const json collapsed = problems_after({{{"cmd", "sheet"}, {"at", {5, 2.5, 4}}, {"dir", {1, 0, 0}}}});
  EXPECT_EQ(collapsed.at("conforming"), false);
  EXPECT_NE(collapsed.at("problems").dump().find("is degenerate"), std::string::npos) << collapsed.at("problems");
  const json spanning = problems_after({{{"cmd", "plane_sheet"}, {"at", {2.73, 2.5, 1.31}}, {"normal", {0.5, 0, 0.866}}},
                                        {{"cmd", "plane_sheet"}, {"at", {7.27, 2.5, 1.31}}, {"normal", {-0.5, 0, 0.866}}}});
  EXPECT_EQ(spanning.at("conforming"), false);
  EXPECT_NE(spanning.at("problems").dump().find("outside the part"), std::string::npos) << spanning.at("problems");

  run_all(session,
          {{{"cmd", "sheet"}, {"at", {5, 2.5, 4}}, {"dir", {1, 0, 0}}},
           {{"cmd", "sheet"}, {"at", {2.73, 2.5, 1.31}}, {"dir", {0.5, 0, 0.866}}},
           {{"cmd", "sheet"}, {"at", {7.27, 2.5, 1.31}}, {"dir", {-0.5, 0, 0.866}}}},
          kModels);
  ASSERT_TRUE(check_and_blocks_agree(session, kModels));
  const json b = session.report().at("blocks");
  EXPECT_EQ(b.at("count"), 8);
  EXPECT_EQ(b.at("conforming"), true) << b.at("problems");
  TempDir dir;
  Verdict v;
  hex_and_verdict(session, {{"cells", 8}}, dir, v);
  EXPECT_EQ(v.hexahedra, 8u * 512u);
  EXPECT_EQ(v.inverted, 0u);
}

}  // namespace
