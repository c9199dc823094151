#pragma once
// Where the project's own files are. An installed t4t keeps its data files under <prefix>/share/t4t
// (the demo model, the configs, the phone page, the Stanford2D3D label maps); a build in the source
// tree finds the same files in the source tree and in ../shared.
#include <filesystem>
#include <string>

namespace t4t {

// T4T_SOURCE_DIR env var if set, else the source dir compiled in, else the current dir.
std::filesystem::path source_dir();
// T4T_SHARED_DIR env var if set, else <source_dir>/../shared.
std::filesystem::path shared_dir();

// The data files' folder: the T4T_DATA_DIR env var if set; else <the running executable's folder>/
// ../share/t4t when it exists (an installed or copied t4t, wherever its prefix was moved); else
// source_dir(). It holds models/demo, configs and web/assist; an installed one also data/stanford2d3d.
std::filesystem::path data_dir();
// The shipped demo model, data_dir()/models/demo/t4t_demo.pth (its input size in size.txt beside it).
std::filesystem::path demo_checkpoint();
// The phone page of `t4t assist --serve`: data_dir()/web/assist.
std::filesystem::path web_assets_dir();
// The Stanford2D3D label maps (semantic_labels.json, name2label.json): data_dir()/data/stanford2d3d
// when it exists, else shared_dir()/data/stanford2d3d.
std::filesystem::path stanford_label_maps_dir();

}  // namespace t4t
