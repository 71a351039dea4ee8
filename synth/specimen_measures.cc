#include "synth/specimen_measures.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/mesh_topology.h"

namespace ento3d {
namespace {

void Accumulate(const SurfaceMeasure& m, SurfaceMeasure* sum) {
  sum->area_mm2 += m.area_mm2;
  sum->volume_mm3 += m.volume_mm3;
}

nlohmann::json MeasureJson(const SurfaceMeasure& m) {
  return {{"area_mm2", m.area_mm2},
          {"volume_mm3", m.volume_mm3},
          {"watertight", m.watertight}};
}

}  // namespace

SurfaceMeasure MeasureSurface(const TriangleMesh& mesh) {
  SurfaceMeasure m;
  m.area_mm2 = mesh.SurfaceArea();
  m.volume_mm3 = SignedVolume(mesh);
  m.watertight =
      AnalyzeTopology(mesh, /*weld_identical_vertices=*/true).IsWatertight();
  return m;
}

SpecimenMeasures MeasureSpecimen(const Specimen& specimen) {
  SpecimenMeasures measures;
  measures.total.watertight = !specimen.primitives.empty();
  for (int p = 1; p < 5; ++p) measures.parts[p].watertight = true;
  for (const SpecimenPrimitive& primitive : specimen.primitives) {
    PrimitiveMeasure m{primitive.name, primitive.part,
                       MeasureSurface(primitive.mesh)};
    SurfaceMeasure& part = measures.parts[static_cast<int>(primitive.part)];
    Accumulate(m.measure, &part);
    part.watertight = part.watertight && m.measure.watertight;
    Accumulate(m.measure, &measures.total);
    measures.total.watertight =
        measures.total.watertight && m.measure.watertight;
    measures.primitives.push_back(std::move(m));
  }
  return measures;
}

void WriteSpecimenMeasuresJson(const std::filesystem::path& path,
                               const SpecimenMeasures& measures) {
  nlohmann::json parts = nlohmann::json::object();
  for (int p = 1; p < 5; ++p) {
    parts[SpecimenPartName(static_cast<SpecimenPart>(p))] =
        MeasureJson(measures.parts[p]);
  }
  nlohmann::json primitives = nlohmann::json::array();
  for (const PrimitiveMeasure& m : measures.primitives) {
    nlohmann::json j = MeasureJson(m.measure);
    j["name"] = m.name;
    j["part"] = SpecimenPartName(m.part);
    primitives.push_back(j);
  }
  const nlohmann::json json = {
      {"units", "mm"},
      {"note",
       "sums over the closed parts of truth/mesh.ply; parts overlap where "
       "they join, so these are not the area and volume of their union"},
      {"total", MeasureJson(measures.total)},
      {"parts", parts},
      {"primitives", primitives}};
  WriteFileAtomically(path, json.dump(1) + "\n");
}

}  // namespace ento3d
