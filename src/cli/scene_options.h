// The scene options shared by `render` and `oracle` (SPEC section 2), and building a Scene from them.
#pragma once

#include "scene/scene.h"
#include "mesh/validation/mesh_repair.h"

#include <CLI/CLI.hpp>

#include <array>
#include <string>

namespace tetscan {

struct SceneOptions {
    std::string meshPath;
    std::string viewPath;
    std::string tfPath;
    std::string field;
    std::string size = "512x512";
    std::string background = "0,0,0";
    double azimuth = 0, elevation = 0, zoom = 1;
    bool quiet = false;
};

void addSceneOptions(CLI::App &cmd, SceneOptions &options);

// Parses "WxH"; throws UsageError for anything else or for sizes outside [1, 65536] per side
// (and at most 2^31 pixels in all, the limit of the image gather).
std::array<int, 2> parseSize(const std::string &text);
std::array<double, 3> parseBackground(const std::string &text);

struct LoadedScene {
    Scene scene;
    RepairReport repairs;
    double readSeconds = 0;
};

// Reads and repairs the mesh, binds the field, builds camera and transfer function. Repairs are
// reported on stderr (never silent) unless `options.quiet`.
LoadedScene loadScene(const SceneOptions &options);

} // namespace tetscan
