// geardyn — where the bundled data (the models of data/, data/golden/) is at run time.
#pragma once

#include <string>

namespace geardyn {

/// The folder holding the bundled models (paper2022.toml, paper2022_as_computed.toml,
/// paper2022_road_load.toml, golden/), without a trailing slash. The first that applies:
///   1. $GEARDYN_DATA_DIR, if set and not empty (not checked);
///   2. installed, relocatable: the file that holds this function — the executable when geardyn is
///      linked statically (the default; the CLI <prefix>/bin/geardyn), the shared library otherwise —
///      is in <prefix>/bin or <prefix>/lib (the configured install directories), and
///      <prefix>/share/geardyn exists. Works for a copied or moved prefix;
///   3. build tree: that file is inside the build tree that compiled the library (also the parent
///      project's, with add_subdirectory) and the source tree's data/ exists;
///   4. installed, fixed: the configured <CMAKE_INSTALL_PREFIX>/share/geardyn, if it exists (a
///      program elsewhere that links the installed library);
///   5. the source tree's data/, if it exists;
///   6. otherwise the path of 4, so that "cannot open" messages name where the data was expected.
std::string data_dir();

}  // namespace geardyn
