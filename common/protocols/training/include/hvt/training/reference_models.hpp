#pragma once
/// The thesis's identified trainer models (thesis §3.5) as identification::Model values, for
/// tests, benchmarks and demos without an identification run. Positions are the device
/// coordinates of the thesis' trials (push-button: travel from the button's rest position;
/// drilling: the ViSHaRD10 axis coordinate, collision at 12.4 cm).

#include "hvt/identification/model.hpp"

namespace hvt::training {

/// Push-button, WKM, regression [ẋ x 1] (Table 3.6): state 0 k = −32, d = 22, f0 = 0 (free
/// space, not passive); state 1 k = 498, d = 61, f0 = −20 from x = 0.037 m; state 2 k = 1012,
/// d = 121, f0 = −55 from x = 0.070 m. initial_position 0.
identification::Model PushButtonTrainerModel();

/// Bone drilling, WKM, s = 4, regression [ẍ ẋ x 1] (Table 3.4, k/d/m/f0): initial 449.1/
/// −259.9/1.9/−33.5; collision from x = 0.124 m: 154.5/3528.3/17.8/−13.1; drilling A from
/// 0.153 m: 31.3/251.5/1.2/32.3; drilling B from 0.162 m: 72.1/108.1/0.5/26.1.
/// initial_position 0.10 m (free space before the skull).
identification::Model DrillingTrainerModel();

}  // namespace hvt::training
