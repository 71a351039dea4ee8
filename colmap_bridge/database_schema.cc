#include "colmap_bridge/database_schema.h"

#include <map>
#include <set>
#include <string>
#include <vector>

#include "colmap_bridge/sqlite_util.h"
#include "core/error.h"

namespace ento3d::internal {
namespace {

// The schema exactly as colmap 3.8's database_creator stores it in
// sqlite_master (spacing included), so that a schema diff against COLMAP's
// own file is empty.
const char* const kCreateSchema[] = {
    "CREATE TABLE IF NOT EXISTS cameras   (camera_id            INTEGER  "
    "PRIMARY KEY AUTOINCREMENT  NOT NULL,    model                INTEGER  "
    "                           NOT NULL,    width                INTEGER  "
    "                           NOT NULL,    height               INTEGER  "
    "                           NOT NULL,    params               BLOB,    "
    "prior_focal_length   INTEGER                             NOT NULL);",
    "CREATE TABLE IF NOT EXISTS images   (image_id   INTEGER  PRIMARY KEY "
    "AUTOINCREMENT  NOT NULL,    name       TEXT                          "
    "      NOT NULL UNIQUE,    camera_id  INTEGER                          "
    "   NOT NULL,    prior_qw   REAL,    prior_qx   REAL,    prior_qy   "
    "REAL,    prior_qz   REAL,    prior_tx   REAL,    prior_ty   REAL,    "
    "prior_tz   REAL,CONSTRAINT image_id_check CHECK(image_id >= 0 and "
    "image_id < 2147483647),FOREIGN KEY(camera_id) REFERENCES "
    "cameras(camera_id));",
    "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);",
    "CREATE TABLE IF NOT EXISTS keypoints   (image_id  INTEGER  PRIMARY KEY  "
    "NOT NULL,    rows      INTEGER               NOT NULL,    cols      "
    "INTEGER               NOT NULL,    data      BLOB,FOREIGN KEY(image_id) "
    "REFERENCES images(image_id) ON DELETE CASCADE);",
    "CREATE TABLE IF NOT EXISTS descriptors   (image_id  INTEGER  PRIMARY KEY "
    " NOT NULL,    rows      INTEGER               NOT NULL,    cols      "
    "INTEGER               NOT NULL,    data      BLOB,FOREIGN KEY(image_id) "
    "REFERENCES images(image_id) ON DELETE CASCADE);",
    "CREATE TABLE IF NOT EXISTS matches   (pair_id  INTEGER  PRIMARY KEY  NOT "
    "NULL,    rows     INTEGER               NOT NULL,    cols     INTEGER   "
    "            NOT NULL,    data     BLOB);",
    "CREATE TABLE IF NOT EXISTS two_view_geometries   (pair_id  INTEGER  "
    "PRIMARY KEY  NOT NULL,    rows     INTEGER               NOT NULL,    "
    "cols     INTEGER               NOT NULL,    data     BLOB,    config   "
    "INTEGER               NOT NULL,    F        BLOB,    E        BLOB,    "
    "H        BLOB,    qvec     BLOB,    tvec     BLOB);",
};

// The columns each table must have for colmap 3.8 to use it. Newer COLMAP
// versions dropped prior_q*/prior_t* (pose_priors table), older ones lack
// two_view_geometries' qvec/tvec.
const std::map<std::string, std::vector<std::string>>& RequiredColumns() {
  static const auto* columns =
      new std::map<std::string, std::vector<std::string>>{
          {"cameras",
           {"camera_id", "model", "width", "height", "params",
            "prior_focal_length"}},
          {"images",
           {"image_id", "name", "camera_id", "prior_qw", "prior_qx", "prior_qy",
            "prior_qz", "prior_tx", "prior_ty", "prior_tz"}},
          {"keypoints", {"image_id", "rows", "cols", "data"}},
          {"descriptors", {"image_id", "rows", "cols", "data"}},
          {"matches", {"pair_id", "rows", "cols", "data"}},
          {"two_view_geometries",
           {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec",
            "tvec"}},
      };
  return *columns;
}

}  // namespace

void CreateColmapSchema(SqliteConnection& connection) {
  for (const char* sql : kCreateSchema) connection.Execute(sql);
}

void CheckColmapSchema(const SqliteConnection& connection) {
  const std::string file = connection.path().string();
  const std::string advice =
      ". It was not written by COLMAP 3.8 (another program, or another "
      "COLMAP version); recreate it with `colmap database_creator` 3.8 or "
      "`ento3d export colmap`";
  std::set<std::string> tables;
  {
    SqliteStatement list(connection,
                         "SELECT name FROM sqlite_master WHERE type='table'");
    while (list.Step()) tables.insert(list.ColumnText(0));
  }
  for (const auto& [table, required] : RequiredColumns()) {
    Require<FormatError>(tables.count(table) > 0, file,
                         ": not a COLMAP 3.8 database: table '", table,
                         "' is missing", advice);
    std::set<std::string> present;
    SqliteStatement info(connection, "PRAGMA table_info(" + table + ")");
    while (info.Step()) present.insert(info.ColumnText(1));
    for (const std::string& column : required) {
      Require<FormatError>(present.count(column) > 0, file,
                           ": not a COLMAP 3.8 database: table '", table,
                           "' has no column '", column, "'", advice);
    }
  }
}

}  // namespace ento3d::internal
