// The true specimen's surface area and volume, per primitive (head, one
// leg, one wing...), per part and in all, from its closed meshes
// (truth/measures.json). Parts overlap where they join the body (a leg's
// base inside the thorax), so the totals are sums over the closed parts,
// not the area and volume of their union.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "synth/scene_specimen.h"

namespace ento3d {

struct SurfaceMeasure {
  double area_mm2 = 0.0;
  double volume_mm3 = 0.0;  // enclosed volume (outward oriented: > 0)
  bool watertight = false;  // closed and consistently oriented
};

struct PrimitiveMeasure {
  std::string name;  // "head", "leg_l1", "wing_r"...
  SpecimenPart part = SpecimenPart::kBody;
  SurfaceMeasure measure;
};

struct SpecimenMeasures {
  std::vector<PrimitiveMeasure> primitives;
  // Sums over the primitives of one part (index: SpecimenPart; 0 unused).
  SurfaceMeasure parts[5];
  // Sums over every primitive; watertight when every primitive is.
  SurfaceMeasure total;
};

// Area, volume and closedness of one closed mesh.
SurfaceMeasure MeasureSurface(const TriangleMesh& mesh);

SpecimenMeasures MeasureSpecimen(const Specimen& specimen);

// {"units": "mm", "note", "total": {...}, "parts": {"body": {...}, ...},
// "primitives": [{"name", "part", "area_mm2", "volume_mm3",
// "watertight"}]}. Atomic; throws FileError when the write fails.
void WriteSpecimenMeasuresJson(const std::filesystem::path& path,
                               const SpecimenMeasures& measures);

}  // namespace ento3d
