#pragma once
/// The volume.json file: a 3D cyclidic structure (docs/volume-json.md).
#include "volume/volume_structure.h"

#include <nlohmann/json.hpp>

#include <string>

namespace dupin {

constexpr int kVolumeJsonVersion = 1;

/// The JSON document; `extra` (may be null) is stored under "solve" (how the layers were made).
nlohmann::json volumeToJson(const VolumeStructure& volume, const std::string& source = "",
                            const nlohmann::json& extra = nullptr);
/// Written atomically; throws OutputError.
void writeVolumeJson(const std::string& path, const VolumeStructure& volume, const std::string& source = "",
                     const nlohmann::json& extra = nullptr);
/// Reads a volume.json and rebuilds the structure from its vertices, faces, base frames and edge
/// vectors (frames of the upper layers and cells recomputed and checked against the file).
/// Throws InputError naming the file and the bad key.
VolumeStructure readVolumeJson(const std::string& path);
VolumeStructure volumeFromJson(const nlohmann::json& doc, const std::string& name);

} // namespace dupin
