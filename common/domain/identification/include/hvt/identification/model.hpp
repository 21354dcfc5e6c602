#pragma once
/// The identified trainer model: switching generalized impedances (3.15), one per discrete
/// state, with switching conditions, the per-sample state sequence and quality figures; and its
/// JSON file format (hvt.skill_model/1):
///
///   { "format": "hvt.skill_model/1", "method": "wkm", "output": "f",
///     "regressors": ["xd","x","1"],
///     "states": [ { "theta": {"xd": 61.0, "x": 498.0, "1": -20.0}, "sigma2": 0.04,
///                   "n_samples": 1500, "stable": true, "passive": true, "note": "...",
///                   "switch_to": [ {"state": 2, "variable": "position", "threshold": 0.070,
///                                   "direction": "rising", "velocity": 0.02, "force": 15.1,
///                                   "count": 1} ] }, ... ],
///     "initial_state": 0, "initial_position": 0.0,
///     "transition_matrix": [[...]], "initial_distribution": [...],   (SS-Imp only)
///     "segments": [ {"start": 0, "end": 1999, "state": 0}, ... ],    (end inclusive)
///     "mean_abs_error": 0.16, "loglik": -1234.5,
///     "derivative": {"half_window": 20}, "details": { method specific } }

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "hvt/identification/regression.hpp"

namespace hvt::identification {

/// JSON with keys kept in insertion order (readable model files).
using Json = nlohmann::ordered_json;

/// Condition to leave a state, read off the boundaries between consecutive segments.
struct SwitchCondition {
  int to_state = 0;
  /// "position" (threshold on x [m]), "velocity" (on xd [m/s]), "time" (time in the state [s],
  /// where neither x nor xd separates the state from its own motion) or "none" (no signal).
  std::string variable = "position";
  double threshold = 0.0;   ///< mean of the variable at the boundaries
  bool rising = true;       ///< the variable increases across the threshold
  double hysteresis = 0.0;  ///< armed only after the variable was this far on its own side
  double velocity = 0.0;    ///< mean velocity at the boundaries [m/s] (information)
  double force = 0.0;       ///< mean measured force at the boundaries [N] (information)
  int count = 0;            ///< boundaries averaged
};

/// One discrete state: f̂ = θᵀ x (3.15).
struct StateModel {
  Eigen::VectorXd theta;  ///< one coefficient per Model::regressors entry
  double sigma2 = 0.0;    ///< residual variance [N²]
  int n_samples = 0;      ///< samples assigned to the state
  bool stable = false;    ///< §3.4 / (3.63): 1/(m s² + d s + k) asymptotically stable
  bool passive = false;   ///< (3.64–3.65): passive w.r.t. (ẋ, f) (offset f0 excluded)
  std::string note;       ///< why (for reports)
  std::vector<SwitchCondition> switch_to;
  /// Validity region: per regressor, the range [lo, hi] its samples lay in (the constant's is
  /// unbounded). Empty = no region (a model file without one, a reordered model).
  Eigen::VectorXd region_lo, region_hi;
  bool has_region() const { return region_lo.size() > 0; }
  /// Where in the phase plane (x, ẋ) the state's samples lay: counts per cell of the model's
  /// PhaseGrid (row-major, ẋ fastest). Empty = none.
  std::vector<int> cells;
};

/// A kSize × kSize grid over the phase plane (x, ẋ) of the recording, its cell edges at the
/// quantiles of the recorded x and ẋ (every row and column of cells holds as many samples: a
/// wipe's 4 mm contact band gets most of them, not one of 16 equal cells over the 32 cm reach):
/// which states were seen where, for the forward run's switching (StateTracker).
struct PhaseGrid {
  static constexpr int kSize = 16;
  bool valid = false;
  double x_edges[kSize + 1] = {}, v_edges[kSize + 1] = {};
  /// True if (x, ẋ) lies in the recorded range (outside it the grid knows nothing).
  bool Inside(double x, double v) const noexcept {
    return x >= x_edges[0] && x <= x_edges[kSize] && v >= v_edges[0] && v <= v_edges[kSize];
  }
  /// The cell of (x, ẋ); outside the recorded range the edge cell. Real-time safe.
  int Cell(double x, double v) const noexcept;
  /// Samples of `state` in the cell and its eight neighbours. Real-time safe.
  int Near(const std::vector<int>& cells, int cell) const noexcept;
  /// Samples of `state` at the cell's x (and `rows` neighbouring rows each side), at any ẋ.
  /// Real-time safe.
  int NearX(const std::vector<int>& cells, int cell, int rows = 1) const noexcept;
};

/// What the model may command as a trainer, taken from its own recording.
struct ModelLimits {
  double recorded_max_abs_force_N = 0.0;  ///< largest |f| of the identified samples
  double force_N = 0.0;         ///< recorded max + margin (3 √σ² of the states); 0 = none
  double force_rate_N_s = 0.0;  ///< largest |Δf|/Δt of the recording [N/s]; 0 = none
  double accel_mps2 = 0.0;      ///< largest |Δẋ|/Δt of the recording [m/s²]; 0 = none
};

/// A run of equal states, `end` inclusive (0-based sample indices).
struct Segment {
  int start = 0;
  int end = 0;
  int state = 0;
};

struct Model {
  std::string method;  ///< "wkm", "ssimp" or "kmeans"
  std::string output = "f";
  std::vector<std::string> regressors;
  std::vector<StateModel> states;
  int initial_state = 0;
  double initial_position = 0.0;         ///< x at the first sample (0 if the trial had none)
  bool has_position = false;             ///< switching conditions are position thresholds
  Eigen::MatrixXd transition;            ///< SS-Imp: a_ij; empty otherwise
  Eigen::VectorXd initial_distribution;  ///< SS-Imp: π; empty otherwise
  std::vector<Segment> segments;
  double mean_abs_error = 0.0;  ///< (3.22) ē_s [N]
  double loglik = 0.0;          ///< SS-Imp: log P(O|λ) (3.44); else Gaussian residual LL
  DerivativeConfig derivative;  ///< how xd/xdd were derived (reused by simulate)
  ModelLimits limits;           ///< from the recording (JSON "limits"; absent = none)
  PhaseGrid grid;               ///< JSON "phase_grid" + per state "cells"; absent = none
  /// One line per switching decision identification took for the user (a condition merged or
  /// refused, a variable other than position chosen); printed by skillid.
  std::vector<std::string> switching_notes;
  Json details = Json::object();

  int num_states() const { return static_cast<int>(states.size()); }
  /// ŷ of state i on regressor row x (size = regressors).
  double Predict(int state, const double* x) const;
};

/// Stability / passivity verdict of one state from its θ (thesis §3.4). m = θ["xdd"], d = θ["xd"],
/// k = θ["x"] (0 when absent). Stable: the characteristic polynomial m s² + d s + k has all
/// coefficients of its degree positive (and is not identically 0). Passive: m, d, k ≥ 0.
void JudgeStability(const std::vector<std::string>& regressors, StateModel* state);

/// Run lengths of a label sequence.
[[nodiscard]] std::vector<Segment> ToSegments(const std::vector<int>& labels);
/// Per-sample labels from segments (n samples). Throws core::InputError if segments do not tile
/// 0…n−1 in order.
[[nodiscard]] std::vector<int> FromSegments(const std::vector<Segment>& segments, int n);

/// Permutation old→new that numbers states in order of first appearance in `labels`; states
/// that never appear come last in their old order.
[[nodiscard]] std::vector<int> OrderByFirstAppearance(const std::vector<int>& labels, int s);

/// θ_i by least squares (3.21) on the samples labelled i. Throws core::InputError if a state has
/// fewer samples than regressors, or SingularDataError naming the state and regressor.
[[nodiscard]] std::vector<StateModel> FitStates(const Regression& reg,
                                                const std::vector<int>& labels, int s);

/// True if every state 0..s−1 labels at least p samples.
[[nodiscard]] bool EveryStateFittable(const std::vector<int>& labels, int s, int p);

/// Boundary refinement (project addition, off in the thesis' plain Step 3): alternately fits θ per
/// state by LS on `labels` and moves every boundary between consecutive segments to the sample
/// that minimises the squared error of the two adjacent states' models, until no boundary moves
/// or `max_rounds`. A boundary never crosses its neighbour, but a segment it shrinks below
/// `min_length` samples is dissolved into the neighbour whose state fits those samples better
/// (unless its state would be left with too few samples to fit): a visit of a few samples is the
/// refinement's artifact, not a state the trial was in, and its boundaries would become
/// switching conditions the forward run takes at the wrong place. Otherwise the run-length
/// structure (the states' order in time) is unchanged. Returns the refined labels and the θ
/// fitted on them in `states`. Stops early (keeping the last good labels) if a state gets too
/// few samples to fit.
[[nodiscard]] std::vector<int> RefineBoundaries(const Regression& reg, std::vector<int> labels,
                                                int s, int max_rounds,
                                                std::vector<StateModel>* states,
                                                int min_length = 1);

/// RefineBoundaries' min_length for a configured `min_segment`: itself if > 0, else from the
/// data's sampling: the samples in 2.5 ms at the median interval of reg.t, at least 2 (the
/// refinement's artifacts are visits of a sample or two; a lever's impact on a rigid wall lasts
/// 10 ms — 20 samples at 2 kHz, which the old default, the differentiator's half window of 20,
/// dissolved). Without time: the differentiator's half window.
[[nodiscard]] int MinSegment(int min_segment, const RegressionConfig& config,
                             const Regression& reg);

/// Completes a model: relabels states by first appearance in `segment_labels`, fills segments,
/// switching conditions, stability, (3.22) ē over `fit_labels`, and the Gaussian log-likelihood
/// (unless the method set it). States in `states` are in the old numbering; `transition` and
/// `initial_distribution` (may be empty) are permuted with them.
[[nodiscard]] Model AssembleModel(const Regression& reg, const std::string& method,
                                  std::vector<StateModel> states,
                                  const std::vector<int>& fit_labels,
                                  const std::vector<int>& segment_labels,
                                  const RegressionConfig& config, Eigen::MatrixXd transition = {},
                                  Eigen::VectorXd initial_distribution = {});

/// (3.22) ē = Σ|y − ŷ_{label}| / n.
[[nodiscard]] double MeanAbsError(const Model& model, const Regression& reg,
                                  const std::vector<int>& labels);

[[nodiscard]] Json ToJson(const Model& model);
/// Throws core::InputError naming `source` and the field for a missing, mistyped or
/// inconsistent field, or an unknown top-level key.
[[nodiscard]] Model FromJson(const Json& j, const std::string& source);
/// Throws core::InputError if the file cannot be written.
void SaveModel(const Model& model, const std::string& path);
/// Parses the text of a model file. Throws core::InputError prefixed with `source` if it is
/// not JSON, or as FromJson.
[[nodiscard]] Model ParseModelText(std::string_view text, const std::string& source);
/// Throws core::InputError if the file cannot be read, is not JSON, or as FromJson.
Model LoadModel(const std::string& path);

}  // namespace hvt::identification
