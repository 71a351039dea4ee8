// Per-view depth maps kept on disk between runs of the matching: each
// reference view's pair-combined depth and confidence (before the
// cross-view filter, normals and fusion), beside a key of everything they
// depend on. A killed densify resumes at the first view without a current
// map, and a densify split by view range over several processes (Slurm
// array tasks) is fused by a last run that finds every map current.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"
#include "daisy_mvs/view_depth.h"

namespace ento3d {

class ViewDepthStore {
 public:
  // Maps live in `folder` (created on the first Save) as NAME.depth.pfm,
  // NAME.confidence.pfm and NAME.key.
  explicit ViewDepthStore(std::filesystem::path folder);

  // The stored depth of view `name` when its key is `key`; nullopt when
  // none is stored, it is stale (another key) or unreadable (warned).
  std::optional<ViewDepth> Load(const std::string& name,
                                const std::string& key) const;
  // Writes the maps atomically, the key last: a map is current only once
  // its key is there.
  void Save(const std::string& name, const std::string& key,
            const ViewDepth& depth) const;

  const std::filesystem::path& folder() const { return folder_; }

 private:
  std::filesystem::path folder_;
};

// What the depth of reference view `view` depends on, as a hex digest: the
// matching options (with the DAISY radius already chosen), the depth range,
// and the pixels, masks, cameras and poses of the view and its neighbours
// (every view it was matched against or carved with).
std::string ViewDepthKey(const std::vector<MvsView>& views, int view,
                         const std::vector<int>& neighbours,
                         const DaisyMvsOptions& options,
                         const BoundingSphere& sphere);

}  // namespace ento3d
