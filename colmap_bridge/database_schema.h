// COLMAP 3.8's database schema: creating it exactly as colmap does, and
// checking that a file has every table and column colmap 3.8 reads. Private
// to colmap_bridge (database.cc).
#pragma once

namespace ento3d::internal {

class SqliteConnection;

// Creates the tables and the index, as `colmap database_creator` does.
void CreateColmapSchema(SqliteConnection& connection);

// Throws FormatError naming the file, the missing table or column and the
// fix when the database is not COLMAP 3.8's (another program, an older
// COLMAP without two_view_geometries, or a newer one whose images table has
// no prior columns). SQLite's own "not a database" error surfaces here too.
void CheckColmapSchema(const SqliteConnection& connection);

}  // namespace ento3d::internal
