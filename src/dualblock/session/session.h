#pragma once
// Session: the state of one blocking job, driven by journal commands (docs/journal.md).
// The CLI and the server both drive it; it knows nothing of argv or HTTP.
#include <filesystem>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/io/model.h"
#include "dualblock/blocks/block_structure.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/validity.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

// A frame field with its metrics and its singularity graph.
struct FrameStage {
  FrameField field;
  FrameFieldMetrics metrics;
  SingularityGraph singularities;
  double max_file_deviation_deg = 0;  // source "file": largest re-orthonormalisation correction
  double seconds = 0;                 // frame field + singularity detection
};

// An accepted sheet: its id (never reused in a session) and the traced sheet.
struct SessionSheet {
  std::uint32_t id = 0;
  std::shared_ptr<const DualSheet> sheet;
};

// The dual structure of the current sheets and its validity.
struct CheckStage {
  DualStructure dual;
  ValidityReport validity;
  double seconds = 0;
};

struct BlockStage {
  BlockStructure blocks;
  double seconds = 0;
};

struct SessionOptions {
  LoadOptions load;     // defaults for "load" (a command's own fields win)
  FrameFieldOptions frame;  // defaults for "frame"
  SheetOptions sheet;       // for "sheet" and "boundary_sheet"
  Callbacks callbacks;  // progress and messages
};

class Session {
 public:
  explicit Session(SessionOptions options = {});

  // Runs one command; relative paths resolve against base_dir. A failed command changes nothing.
  Status execute(const nlohmann::json& command, const std::filesystem::path& base_dir);

  const Model* model() const { return model_.get(); }
  const FrameStage* frames() const { return frames_.get(); }
  const std::vector<SessionSheet>& sheets() const { return sheets_; }
  const CheckStage* check() const { return check_.get(); }
  const BlockStage* blocks() const { return blocks_.get(); }
  // The report of everything computed so far (keys of docs/journal.md).
  nlohmann::json report() const;

 private:
  Status load(const nlohmann::json& command, const std::filesystem::path& base_dir);
  Status frame(const nlohmann::json& command);
  Status add_sheet(const nlohmann::json& command, bool boundary);
  Status remove_sheet(const nlohmann::json& command);
  Status run_check(const nlohmann::json& command);
  Status run_blocks();
  std::vector<SheetRef> sheet_refs() const;
  // Lazily built per model; they keep references into *model_.
  const TetLocator& locator();
  const BoundaryProjector& projector();

  SessionOptions options_;
  std::shared_ptr<const Model> model_;
  std::shared_ptr<const FrameStage> frames_;  // downstream of model_: reset when it changes
  std::vector<SessionSheet> sheets_;          // downstream of frames_
  std::uint32_t next_sheet_id_ = 1;
  std::shared_ptr<const CheckStage> check_;   // downstream of sheets_
  std::shared_ptr<const BlockStage> blocks_;  // downstream of check_
  std::shared_ptr<TetLocator> locator_;
  std::shared_ptr<BoundaryProjector> projector_;
};

struct JournalRunResult {
  Status status = Ok{};
  std::size_t commands_run = 0;
  std::size_t failed_line = 0;  // 0 when all ran
};

// Runs every command of the journal file in order, stopping at the first failure
// (its message starts with "FILE:LINE:"). What ran before stays in the session.
JournalRunResult run_journal(Session& session, const std::filesystem::path& journal);

}  // namespace dualblock
