// The shots of one acquisition, in the order the rig takes them: every view
// (tilt-major, pan-minor) at one rail position, then the rail steps toward
// the specimen (docs/methods.md §1). Files are raw/NAME_sKK.EXT, the names
// `ento3d stack` and `ento3d synth` use.
#pragma once

#include <string>
#include <vector>

#include "core/rig_model.h"
#include "rigctl/motion_controller.h"

namespace ento3d {

struct PlannedShot {
  int index = 0;  // position in the plan, from 0
  int slice = 0;  // focus slice (rail step)
  RigView view;
  RigPosition target;  // commanded tilt, pan and rail
  std::string stem;    // "t0_p00_s00"
};

std::vector<PlannedShot> MakeAcquisitionPlan(const RigModel& rig);

// "t0_p00" slice 3 -> "t0_p00_s03".
std::string SliceStem(const std::string& view_name, int slice);

}  // namespace ento3d
