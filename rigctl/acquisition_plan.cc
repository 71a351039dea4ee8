#include "rigctl/acquisition_plan.h"

#include <cstdio>

namespace ento3d {

std::string SliceStem(const std::string& view_name, int slice) {
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), "_s%02d", slice);
  return view_name + suffix;
}

std::vector<PlannedShot> MakeAcquisitionPlan(const RigModel& rig) {
  const RigConfig& config = rig.config();
  std::vector<PlannedShot> plan;
  for (int s = 0; s < config.acquisition.focus_slices; ++s) {
    for (const RigView& view : rig.views()) {
      PlannedShot shot;
      shot.index = static_cast<int>(plan.size());
      shot.slice = s;
      shot.view = view;
      shot.target = {view.tilt_deg, view.pan_deg,
                     s * config.geometry.rail_step_mm};
      shot.stem = SliceStem(view.name, s);
      plan.push_back(shot);
    }
  }
  return plan;
}

}  // namespace ento3d
