#pragma once
// Session: the state of one blocking job, driven by journal commands (docs/journal.md).
// The CLI and the server both drive it; it knows nothing of argv or HTTP.
#include <filesystem>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "dualblock/assist/auto_search.h"
#include "dualblock/assist/suggest_sheets.h"
#include "dualblock/assist/trace_command.h"
#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/io/model.h"
#include "dualblock/blocks/block_structure.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/validity.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/sheets/scan_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

// A sheet of the previous field traced again, from its command, on a new one (a second `frame`).
struct RetracedSheet {
  std::uint32_t id = 0;
  SheetStatus was = SheetStatus::closed, status = SheetStatus::closed;
  std::size_t tets_before = 0, tets = 0;
};

// A frame field with its metrics and its singularity graph.
struct FrameStage {
  FrameField field;
  FrameFieldMetrics metrics;
  SingularityGraph singularities;
  double max_file_deviation_deg = 0;  // source "file": largest re-orthonormalisation correction
  std::optional<double> tau;          // source "generate": the MBO diffusion time factor used
  double seconds = 0;                 // frame field + singularity detection (+ re-tracing the sheets)
  std::vector<RetracedSheet> retraced;  // the sheets there were, in id order, traced on this field
};

// An accepted sheet: its id (never reused in a session), the command that traced it (its pick: a
// new frame field traces it again from there) and the traced sheet.
struct SessionSheet {
  std::uint32_t id = 0;
  nlohmann::json command;
  std::shared_ptr<const DualSheet> sheet;
};

// A `scan` on the current field: its command and what each offset gave (a report, not a sheet).
struct ScanStage {
  nlohmann::json command;
  SheetScan scan;
  double range = 0;
  double seconds = 0;
};

// The dual structure of the current sheets and its validity.
struct CheckStage {
  DualStructure dual;
  ValidityReport validity;
  bool relax_3_5 = false;  // the command's option: a check asked again with the same one changes nothing
  double seconds = 0;
};

struct BlockStage {
  BlockStructure blocks;
  // Blocks whose angle at a boundary edge or corner is 180 degrees or more (find_flat_block_angles):
  // no mesh of them is good at any resolution; the sheets there must change.
  std::vector<std::string> angle_problems;
  double seconds = 0;
};

// The hex mesh of the blocks, its quality and the options it was made with.
struct HexStage {
  HexMesh mesh;
  HexQuality quality;
  HexMeshOptions options;
  HexMeshPasses passes;  // what ran after the interpolation
  double volume = 0;          // of the hexes (hex_mesh_volume)
  double covered_volume = 0;  // of the part the hexes cover (hex_mesh_volume_to_facets)
  double part_volume = 0;  // of the part's tets: the mesh covers the part when the two agree
  double seconds = 0;
};

// A `suggest` on the current sheets: a report, not a state (shown while the sheets and field are these).
struct SuggestStage {
  nlohmann::json command;
  SuggestResult result;
  std::vector<std::uint32_t> sheet_ids;  // the sheets it was made for
  const FrameStage* frames = nullptr;    // on this field
};

// What an `auto` did: the search, the verdict of the state it left and the commands that give it.
struct AutoStage {
  nlohmann::json command;
  AutoResult search;
  std::string status;                   // "blocked" or "partial"
  std::vector<nlohmann::json> commands;  // the sheets' commands, then check, blocks and hex as run
  double time_limit_s = 0;
  double seconds = 0;
};

struct SessionOptions {
  LoadOptions load;     // defaults for "load" (a command's own fields win)
  FrameFieldOptions frame;  // defaults for "frame"
  SheetOptions sheet;       // for "sheet" and "boundary_sheet"
  Callbacks callbacks;  // progress and messages
  // When set, every accepted command is appended to this file as one JSON line, flushed and
  // synced before execute() returns, so an interrupted session resumes with `dualblock run`.
  std::optional<std::filesystem::path> journal_path;
  // States kept for undo; the oldest go first, so that a long session's memory stays bounded
  // (each state may hold a hex mesh). A journal replays the same with the same depth.
  std::size_t undo_depth = 100;
  // Whether a command's own "trust_geo": true is honoured. A journal is a file like a .geo: the CLI
  // and the server honour it only under --trust-geo; a program calling the library decides itself.
  bool commands_may_trust_geo = true;
  // Replaying a journal at another resolution (`dualblock run --tets/--tets-scale`): every "load"
  // meshes with `load_tets` tets, or its own count (or the count its size gives) times
  // `load_tets_scale`. The commands recorded stay the journal's.
  std::optional<std::size_t> load_tets;
  std::optional<double> load_tets_scale;
};

// Everything a command can change. Stages are shared and immutable, so a snapshot (for undo) is
// a handful of pointer copies.
struct SessionState {
  std::shared_ptr<const Model> model;
  std::shared_ptr<const FrameStage> frames;  // downstream of model: reset when it changes
  std::vector<SessionSheet> sheets;          // downstream of frames (a new field re-traces them)
  std::uint32_t next_sheet_id = 1;
  std::vector<std::shared_ptr<const ScanStage>> scans;  // downstream of frames; `scan` is not undone on its own
  std::shared_ptr<const CheckStage> check;   // downstream of sheets
  std::shared_ptr<const BlockStage> blocks;  // downstream of check
  std::shared_ptr<const HexStage> hex;       // downstream of blocks
  std::shared_ptr<const SuggestStage> suggest;  // reported while its sheets are the current ones
  std::shared_ptr<const AutoStage> auto_run;    // the last `auto` (dropped by load and frame)
};

// One step of the undo history: what undoing (or redoing) it does, in words ("sheet #5", "check")
// and as the command that made it.
struct HistoryStep {
  std::string label;
  nlohmann::json command;
};

class Session {
 public:
  explicit Session(SessionOptions options = {});

  // Runs one command; relative paths resolve against base_dir. A failed command changes nothing and
  // is not journaled. "undo" and "redo" step through the states before and after each accepted
  // state-changing command (every command but "export" and "scan", which only report). A command
  // whose inputs did not change (a second "check", "blocks" or the same "hex") keeps its results
  // and those after it, and is no undo step: it is journaled, and changed() says false.
  Status execute(const nlohmann::json& command, const std::filesystem::path& base_dir);
  // Whether the last accepted command changed the state (undo and redo do).
  bool changed() const { return changed_; }

  // Traces the sheet of a "sheet" or "boundary_sheet" command without accepting it. Executing the
  // same command next, on the same frame field, accepts this sheet without tracing it again.
  Expected<std::shared_ptr<const DualSheet>> preview_sheet(const nlohmann::json& command);

  // The point locator of the loaded model (built on first use; needs a model).
  const TetLocator& tet_locator() { return locator(); }

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  // What undo would undo, oldest first (the last one is undone first), and what redo would redo,
  // next first. O(depth) copies.
  std::vector<HistoryStep> undo_history() const;
  std::vector<HistoryStep> redo_history() const;
  // The accepted commands, in order (undo and redo included): replayed, they give this state.
  const std::vector<nlohmann::json>& journal() const { return journal_; }

  const Model* model() const { return state_.model.get(); }
  const FrameStage* frames() const { return state_.frames.get(); }
  const std::vector<SessionSheet>& sheets() const { return state_.sheets; }
  const CheckStage* check() const { return state_.check.get(); }
  const BlockStage* blocks() const { return state_.blocks.get(); }
  const HexStage* hex() const { return state_.hex.get(); }
  const SessionState& state() const { return state_; }
  // The report of everything computed so far (keys of docs/journal.md).
  nlohmann::json report() const;

 private:
  Status load(const nlohmann::json& command, const std::filesystem::path& base_dir);
  Status frame(const nlohmann::json& command);
  Status retrace_sheets(FrameStage& stage);  // on state_.frames == &stage
  Status add_sheet(const nlohmann::json& command);  // sheet, boundary_sheet or plane_sheet
  Status remove_sheet(const nlohmann::json& command);
  Status run_scan(const nlohmann::json& command);
  Status run_check(const nlohmann::json& command);
  Status run_blocks();
  Status run_hex(const nlohmann::json& command);
  Status run_suggest(const nlohmann::json& command);
  Status run_auto(const nlohmann::json& command);
  AutoVerdict verify_sheets(const std::vector<AssistSheet>& sheets);  // blocks + hex cells 3, state restored
  Status finish_auto(AutoStage& stage);  // check, blocks, hex of the chosen sheets; the status
  std::vector<AssistSheet> assist_sheets() const;
  Status run_export(const nlohmann::json& command, const std::filesystem::path& base_dir) const;
  Status dispatch(const std::string& cmd, const nlohmann::json& command, const std::filesystem::path& base_dir);
  Status append_to_journal_file(const nlohmann::json& command);
  Expected<DualSheet> trace(const nlohmann::json& command);
  SheetTracer tracer();  // needs a model and a frame field
  std::vector<SheetRef> sheet_refs() const;
  // Lazily built per model; they keep references into *model_.
  const TetLocator& locator();
  const BoundaryProjector& projector();

  SessionOptions options_;
  SessionState state_;
  // A state with the step that leaves it (undo_) or leads back to it (redo_).
  struct Snapshot {
    SessionState state;
    HistoryStep step;
  };
  std::vector<Snapshot> undo_, redo_;
  bool changed_ = false;
  bool dropped_undo_ = false;  // undo_depth reached at least once
  std::vector<nlohmann::json> journal_;
  struct Preview {
    nlohmann::json command;
    std::shared_ptr<const DualSheet> sheet;
    std::shared_ptr<const FrameStage> frames;  // traced on this field
  };
  std::optional<Preview> preview_;
  // Built on demand for the model they point into (state_.model may change under undo).
  const Model* searches_model_ = nullptr;
  std::shared_ptr<TetLocator> locator_;
  std::shared_ptr<BoundaryProjector> projector_;
};

struct JournalRunResult {
  Status status = Ok{};
  std::size_t commands_run = 0;
  std::size_t failed_line = 0;  // 0 when all ran (or the journal could not be read)
  nlohmann::json failed_command;  // the failing line's command; null when it did not parse
  std::string failed_message;     // the error without its "FILE:LINE: " prefix
  std::size_t torn_line = 0;    // a last line without its newline that does not parse: skipped (0: none)
  std::string torn_message;     // "FILE:LINE: ..." for the torn line
};

// Runs every command of the journal file in order, stopping at the first failure
// (its message starts with "FILE:LINE:"). What ran before stays in the session. A torn last line
// (see parse_journal) is skipped and reported in torn_line; the run still succeeds.
JournalRunResult run_journal(Session& session, const std::filesystem::path& journal);

}  // namespace dualblock
