// ento3d export colmap / import colmap|middlebury|dtu: move cameras and
// poses between ento3d's specimen folders, COLMAP projects and models, and
// the calibration files of public multi-view datasets. All the format work
// is in colmap_bridge/; this file only parses options and prints summaries.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "colmap_bridge/colmap_project.h"
#include "colmap_bridge/dtu.h"
#include "colmap_bridge/middlebury.h"
#include "colmap_bridge/model_io.h"
#include "colmap_bridge/reconstruction_ply.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

// "export" and "import" may also be used by other commands' files: share
// the parent subcommand instead of adding it twice.
CLI::App* GetOrAddSubcommand(CLI::App& app, const std::string& name,
                             const std::string& description) {
  try {
    return app.get_subcommand(name);
  } catch (const CLI::OptionNotFound&) {
    CLI::App* sub = app.add_subcommand(name, description);
    sub->require_subcommand(1);
    return sub;
  }
}

// Where and how an import writes its result.
struct ImportOutput {
  std::string out;    // model folder, or PLY file with ply
  bool ply = false;   // write a PLY of points and camera centres
  bool text = false;  // COLMAP text model instead of binary
};

void AddOutputOptions(CLI::App* cmd, ImportOutput* output) {
  cmd->add_option("--out", output->out,
                  "Output COLMAP model folder (or PLY file with --ply)")
      ->required();
  cmd->add_flag("--ply", output->ply,
                "Write a PLY of the 3D points and camera centres instead");
  cmd->add_flag("--text", output->text,
                "Write COLMAP's text model (default: binary)");
}

void WriteOutput(const Reconstruction& reconstruction,
                 const ImportOutput& output) {
  const fs::path out(output.out);
  if (output.ply) {
    WriteReconstructionPly(out, reconstruction);
    std::printf("wrote %s: %zu points and %zu camera centres\n",
                out.string().c_str(), reconstruction.points3D().size(),
                reconstruction.images().size());
    return;
  }
  const ModelFormat format =
      output.text ? ModelFormat::kText : ModelFormat::kBinary;
  WriteModel(out, reconstruction, format);
  std::printf(
      "wrote %s (COLMAP %s model): %zu cameras, %zu images, %zu "
      "points\n",
      out.string().c_str(), ModelFormatName(format).c_str(),
      reconstruction.cameras().size(), reconstruction.images().size(),
      reconstruction.points3D().size());
}

struct ExportCommandOptions {
  std::string folder;  // the specimen folder
  std::string out;     // project folder; default FOLDER/colmap
  bool text = false;
  ColmapExportOptions export_options;
};

void RunExport(const ExportCommandOptions& options) {
  const fs::path folder(options.folder);
  const fs::path out =
      options.out.empty() ? folder / "colmap" : fs::path(options.out);
  ColmapExportOptions export_options = options.export_options;
  if (options.text) export_options.model_format = ModelFormat::kText;
  const ColmapExportSummary summary =
      ExportColmapProject(folder, out, export_options);
  std::printf(
      "wrote COLMAP project %s: database.db, %zu images, %zu masks, "
      "sparse/0 (%s)\n",
      out.string().c_str(), summary.num_images, summary.num_masks,
      ModelFormatName(export_options.model_format).c_str());
  if (!summary.skipped.empty()) {
    std::printf("skipped %zu views without an image:", summary.skipped.size());
    for (const std::string& name : summary.skipped) {
      std::printf(" %s", name.c_str());
    }
    std::printf("\n");
  }
}

void AddExportColmap(CLI::App& app) {
  CLI::App* parent = GetOrAddSubcommand(
      app, "export", "Write a specimen's data for another program");
  auto options = std::make_shared<ExportCommandOptions>();
  CLI::App* cmd = parent->add_subcommand(
      "colmap",
      "Specimen folder -> COLMAP project (database with rig priors, images, "
      "masks, sparse/0) that opens in the COLMAP GUI");
  cmd->add_option("folder", options->folder,
                  "Specimen folder with rig.yaml and images/")
      ->required();
  cmd->add_option("--out", options->out,
                  "Project folder (default: FOLDER/colmap)");
  cmd->add_flag("--text", options->text,
                "Write sparse/0 as a text model (default: binary)");
  cmd->add_flag("--copy-images", options->export_options.copy_images,
                "Copy the images instead of linking them");
  cmd->add_flag("--skip-missing", options->export_options.skip_missing_images,
                "Leave out views that have no image instead of failing");
  cmd->add_flag("--overwrite", options->export_options.overwrite,
                "Replace an existing database.db");
  cmd->callback([options] { RunExport(*options); });
}

void AddImportColmap(CLI::App* parent) {
  struct Options {
    std::string path;
    std::string images;
    ImportOutput output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = parent->add_subcommand(
      "colmap", "COLMAP project or model folder -> model or PLY");
  cmd->add_option("path", options->path,
                  "A COLMAP project (with sparse/0 or sparse/) or a model "
                  "folder")
      ->required();
  cmd->add_option("--images", options->images,
                  "Check the model's images against this folder (default: "
                  "the project's images/)");
  AddOutputOptions(cmd, &options->output);
  cmd->callback([options] {
    const ColmapImport imported =
        ImportColmap(options->path, fs::path(options->images));
    std::printf("read %s\n", imported.model_folder.string().c_str());
    WriteOutput(imported.reconstruction, options->output);
  });
}

void AddImportMiddlebury(CLI::App* parent) {
  struct Options {
    std::string par;
    bool millimetres = false;
    MiddleburyOptions reader;
    ImportOutput output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = parent->add_subcommand(
      "middlebury", "Middlebury *_par.txt calibration -> COLMAP model");
  cmd->add_option("par_file", options->par, "The *_par.txt file")->required();
  cmd->add_flag("--mm", options->millimetres,
                "Scale the world from metres to millimetres");
  cmd->add_option("--scale", options->reader.scale,
                  "Multiply world coordinates by this instead");
  cmd->add_option("--width", options->reader.width,
                  "Image width (default: read from the first image)");
  cmd->add_option("--height", options->reader.height,
                  "Image height (default: read from the first image)");
  AddOutputOptions(cmd, &options->output);
  cmd->callback([options] {
    MiddleburyOptions reader = options->reader;
    if (options->millimetres) reader.scale *= 1000.0;
    WriteOutput(ReadMiddleburyPar(options->par, reader), options->output);
  });
}

void AddImportDtu(CLI::App* parent) {
  struct Options {
    std::string npz;
    std::string images;
    DtuOptions reader;
    ImportOutput output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = parent->add_subcommand(
      "dtu", "DTU/IDR cameras_sphere.npz -> COLMAP model (millimetres)");
  cmd->add_option("npz", options->npz, "The cameras_sphere.npz file")
      ->required();
  cmd->add_option("--images", options->images,
                  "Image folder, sorted in view order (default: image/ or "
                  "images/ beside the file)");
  cmd->add_flag("--unit-sphere", options->reader.unit_sphere,
                "Use scale_mat's normalised frame instead of millimetres");
  cmd->add_option("--width", options->reader.width, "Image width");
  cmd->add_option("--height", options->reader.height, "Image height");
  AddOutputOptions(cmd, &options->output);
  cmd->callback([options] {
    DtuOptions reader = options->reader;
    reader.images_dir = options->images;
    WriteOutput(ReadDtuCameras(options->npz, reader), options->output);
  });
}

}  // namespace

void AddColmapCommands(CLI::App& app) {
  AddExportColmap(app);
  CLI::App* import = GetOrAddSubcommand(
      app, "import", "Read another program's data into ento3d's formats");
  AddImportColmap(import);
  AddImportMiddlebury(import);
  AddImportDtu(import);
}

}  // namespace ento3d::cli
