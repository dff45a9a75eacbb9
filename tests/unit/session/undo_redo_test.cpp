// Undo/redo on every state-changing command, the journal the session keeps and writes, resuming it.
#include <gtest/gtest.h>

#include <fstream>

#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

const std::filesystem::path kCube = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models" / "cube.geo";

std::vector<json> cube_commands() {
  return {
      json{{"cmd", "load"}, {"path", kCube.string()}, {"tets", 6000}},
      json{{"cmd", "frame"}},
      json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {1, 0, 0}}},
      json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 1, 0}}},
      json{{"cmd", "boundary_sheet"}, {"at", {0.5, 0.5, 1.0}}},
      json{{"cmd", "remove_sheet"}, {"id", 3}},
      json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 0, 1}}},
      json{{"cmd", "check"}},
      json{{"cmd", "blocks"}},
      json{{"cmd", "hex"}, {"cells", 2}},
  };
}

// Timings differ from run to run; everything else must match.
json without_timings(json report) {
  report.erase("timings_s");
  if (report.contains("model")) report["model"].erase("load_seconds");
  for (auto& [key, value] : report.items())
    if (value.is_object()) {
      value.erase("seconds");
      value.erase("read_seconds");
      value.erase("mesh_seconds");
      value.erase("load_seconds");
    }
  if (report.contains("sheets"))
    for (auto& s : report["sheets"]) s.erase("time_ms");
  return report;
}

TEST(UndoRedo, EveryCommandUndoesAndRedoesToTheSameReport) {
  Session session;
  const auto commands = cube_commands();
  for (const json& command : commands) {
    const json before = without_timings(session.report());
    ASSERT_TRUE(session.execute(command, ".").ok()) << command.dump();
    const json after = without_timings(session.report());
    ASSERT_NE(before, after) << command.dump();
    ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
    EXPECT_EQ(without_timings(session.report()), before) << "undo of " << command.dump();
    ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
    EXPECT_EQ(without_timings(session.report()), after) << "redo of " << command.dump();
  }
  ASSERT_NE(session.blocks(), nullptr);
  EXPECT_EQ(session.blocks()->blocks.blocks.size(), 1u);
  EXPECT_EQ(session.hex()->mesh.hexes.size(), 8u);
  // 10 commands, each with an undo and a redo.
  EXPECT_EQ(session.journal().size(), 30u);
}

TEST(UndoRedo, UndoAllTheWayBackThenRedoAll) {
  Session session;
  const auto commands = cube_commands();
  for (const json& command : commands) ASSERT_TRUE(session.execute(command, ".").ok());
  const json full = without_timings(session.report());
  for (std::size_t i = 0; i < commands.size(); ++i) ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  EXPECT_EQ(session.model(), nullptr);
  EXPECT_FALSE(session.can_undo());
  auto nothing = session.execute(json{{"cmd", "undo"}}, ".");
  ASSERT_FALSE(nothing.ok());
  EXPECT_EQ(nothing.error().message, "'undo': there is nothing to undo");
  for (std::size_t i = 0; i < commands.size(); ++i) ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
  EXPECT_FALSE(session.can_redo());
  EXPECT_EQ(without_timings(session.report()), full);
}

// A command whose inputs did not change keeps its results and those after it, and is no undo step
// (a Check clicked after Hex threw the blocks and the hex mesh away).
TEST(UndoRedo, ARepeatedCommandKeepsLaterResultsAndIsNoStep) {
  Session session;
  for (const json& command : cube_commands()) ASSERT_TRUE(session.execute(command, ".").ok());
  const CheckStage* check = session.check();
  const BlockStage* blocks = session.blocks();
  const HexStage* hex = session.hex();
  ASSERT_NE(hex, nullptr);
  const std::size_t steps = session.undo_history().size(), journaled = session.journal().size();
  for (const json& again : {json{{"cmd", "check"}}, json{{"cmd", "blocks"}}, json{{"cmd", "hex"}, {"cells", 2}}}) {
    ASSERT_TRUE(session.execute(again, ".").ok()) << again.dump();
    EXPECT_FALSE(session.changed()) << again.dump();
    EXPECT_EQ(session.check(), check);
    EXPECT_EQ(session.blocks(), blocks);
    EXPECT_EQ(session.hex(), hex);
  }
  EXPECT_EQ(session.undo_history().size(), steps);
  EXPECT_EQ(session.journal().size(), journaled + 3);  // journaled all the same: a replay does the same
  // Undo undoes the hex mesh, as before the repeated commands; a repeated check keeps the redo.
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  EXPECT_EQ(session.hex(), nullptr);
  ASSERT_TRUE(session.execute(json{{"cmd", "check"}}, ".").ok());
  EXPECT_TRUE(session.can_redo());
  ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
  EXPECT_EQ(session.hex(), hex);
  // Other options are other inputs: a new hex mesh, or a new check (which drops blocks and hexes).
  ASSERT_TRUE(session.execute(json{{"cmd", "hex"}, {"cells", 3}}, ".").ok());
  EXPECT_TRUE(session.changed());
  EXPECT_EQ(session.hex()->mesh.hexes.size(), 27u);
  ASSERT_TRUE(session.execute(json{{"cmd", "check"}, {"relax_3_5", true}}, ".").ok());
  EXPECT_TRUE(session.changed());
  EXPECT_NE(session.check(), check);
  EXPECT_EQ(session.blocks(), nullptr);
  EXPECT_EQ(session.undo_history().size(), steps + 2);
}

// The history says what undo and redo would do, in the words of the UI's buttons.
TEST(UndoRedo, HistoryLabelsEachStep) {
  Session session;
  for (const json& command : cube_commands()) ASSERT_TRUE(session.execute(command, ".").ok());
  std::vector<std::string> labels;
  for (const HistoryStep& step : session.undo_history()) labels.push_back(step.label);
  const std::vector<std::string> expected = {"load cube.geo", "frame field", "sheet #1", "sheet #2", "boundary sheet #3",
                                             "remove sheet #3", "sheet #4", "check", "blocks", "hex mesh"};
  EXPECT_EQ(labels, expected);
  EXPECT_EQ(session.undo_history().back().command, cube_commands().back());
  EXPECT_TRUE(session.redo_history().empty());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  ASSERT_EQ(session.redo_history().size(), 3u);
  EXPECT_EQ(session.redo_history()[0].label, "check");  // redone first
  EXPECT_EQ(session.redo_history()[2].label, "hex mesh");
  EXPECT_EQ(session.undo_history().back().label, "sheet #4");
}

// An undone sheet's id is not given to the next sheet.
TEST(UndoRedo, SheetIdsAreNotReusedAfterUndo) {
  Session session;
  const auto commands = cube_commands();
  for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  ASSERT_TRUE(session.execute(commands[3], ".").ok());
  ASSERT_EQ(session.sheets().size(), 1u);
  EXPECT_EQ(session.sheets()[0].id, 2u);
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
  ASSERT_TRUE(session.execute(commands[2], ".").ok());
  EXPECT_EQ(session.sheets().back().id, 3u);
}

// A long session keeps the last undo_depth states, not all of them.
TEST(UndoRedo, TheUndoHistoryKeepsTheLastDepthStates) {
  SessionOptions options;
  options.undo_depth = 4;
  Session session(options);
  const auto commands = cube_commands();
  for (std::size_t i = 0; i < 8; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  EXPECT_EQ(session.report()["sheets"].size(), 2u);  // the state after load, frame and two sheets
  auto more = session.execute(json{{"cmd", "undo"}}, ".");
  ASSERT_FALSE(more.ok());
  EXPECT_EQ(more.error().message, "'undo': there is nothing more to undo (the last 4 states are kept)");
  ASSERT_NE(session.model(), nullptr);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(session.execute(json{{"cmd", "redo"}}, ".").ok());
  EXPECT_NE(session.check(), nullptr);
}

TEST(UndoRedo, ExportIsJournaledButNotUndone) {
  dualblock::testing::TempDir dir;
  Session session;
  for (const json& command : cube_commands()) ASSERT_TRUE(session.execute(command, ".").ok());
  const std::size_t journaled = session.journal().size();
  ASSERT_TRUE(session.execute(json{{"cmd", "export"}, {"path", "cube.vtu"}}, dir.path()).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "cube.vtu"));
  EXPECT_EQ(session.journal().size(), journaled + 1);
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());  // undoes "hex", not the export
  EXPECT_EQ(session.hex(), nullptr);
  EXPECT_NE(session.blocks(), nullptr);
}

TEST(UndoRedo, UndoDoesNotRecomputeTheFrameField) {
  Session session;
  const auto commands = cube_commands();
  for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
  const FrameStage* frames = session.frames();
  ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
  EXPECT_EQ(session.frames(), frames);  // the same object: nothing recomputed
  ASSERT_TRUE(session.execute(commands[3], ".").ok());
  EXPECT_EQ(session.frames(), frames);
  EXPECT_FALSE(session.can_redo());  // a new command drops the redo history
}

TEST(UndoRedo, AFailedCommandChangesNothingAndIsNotJournaled) {
  Session session;
  const auto commands = cube_commands();
  for (std::size_t i = 0; i < 4; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
  const json before = session.report();
  const std::size_t journaled = session.journal().size();
  const std::vector<json> failing = {
      json{{"cmd", "sheet"}, {"at", {5, 5, 5}}, {"dir", {1, 0, 0}}},        // outside the part
      json{{"cmd", "remove_sheet"}, {"id", 42}},                           // no such sheet
      json{{"cmd", "load"}, {"path", "no/such/file.step"}},                // unreadable
      json{{"cmd", "blocks"}},                                             // two sheets: invalid
      json{{"cmd", "redo"}},                                               // nothing to redo
      json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}},                     // missing field
  };
  for (const json& command : failing) {
    EXPECT_FALSE(session.execute(command, ".").ok()) << command.dump();
    EXPECT_EQ(session.report(), before) << command.dump();
    EXPECT_EQ(session.journal().size(), journaled) << command.dump();
  }
  EXPECT_EQ(session.sheets().size(), 2u);
  EXPECT_EQ(session.check(), nullptr);  // the failed "blocks" ran no check that stayed
}

TEST(UndoRedo, PreviewChangesNothing) {
  Session session;
  const auto commands = cube_commands();
  for (std::size_t i = 0; i < 2; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
  const json before = session.report();
  auto preview = session.preview_sheet(commands[2]);
  ASSERT_TRUE(preview.ok()) << preview.error().message;
  EXPECT_GT((*preview)->pieces.size(), 0u);
  EXPECT_EQ(session.report(), before);
  EXPECT_TRUE(session.journal().size() == 2u);
  auto wrong = session.preview_sheet(json{{"cmd", "frame"}});
  ASSERT_FALSE(wrong.ok());
  // The accepted sheet is the previewed one.
  ASSERT_TRUE(session.execute(commands[2], ".").ok());
  EXPECT_EQ(session.sheets().back().sheet->pieces.size(), (*preview)->pieces.size());
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SessionJournal, WrittenAsItGoesAndResumes) {
  dualblock::testing::TempDir dir;
  const auto journal = dir.path() / "session.jsonl";
  const auto commands = cube_commands();
  json interrupted_report;
  {
    SessionOptions options;
    options.journal_path = journal;
    Session session(options);
    for (std::size_t i = 0; i < 5; ++i) ASSERT_TRUE(session.execute(commands[i], ".").ok());
    ASSERT_TRUE(session.execute(json{{"cmd", "undo"}}, ".").ok());
    EXPECT_FALSE(session.execute(json{{"cmd", "remove_sheet"}, {"id", 9}}, ".").ok());  // not journaled
    interrupted_report = without_timings(session.report());
    // The file holds exactly the accepted commands, one per line, at every moment.
    std::string expected;
    for (const json& c : session.journal()) expected += c.dump() + "\n";
    EXPECT_EQ(read_all(journal), expected);
  }  // the session ends here as if interrupted
  Session resumed;
  const JournalRunResult result = run_journal(resumed, journal);
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  EXPECT_EQ(result.commands_run, 6u);
  EXPECT_EQ(without_timings(resumed.report()), interrupted_report);
  // And the resumed session can redo what was undone before the interruption.
  ASSERT_TRUE(resumed.execute(json{{"cmd", "redo"}}, ".").ok());
  EXPECT_EQ(resumed.sheets().size(), 3u);
}

TEST(SessionJournal, UnwritableJournalRefusesTheCommand) {
  dualblock::testing::TempDir dir;
  SessionOptions options;
  options.journal_path = dir.path() / "missing_folder" / "session.jsonl";
  Session session(options);
  auto ok = session.execute(cube_commands()[0], ".");
  ASSERT_FALSE(ok.ok());
  EXPECT_NE(ok.error().message.find("missing_folder/session.jsonl: cannot append"), std::string::npos) << ok.error().message;
  EXPECT_EQ(session.model(), nullptr);
  EXPECT_TRUE(session.journal().empty());
}

}  // namespace
