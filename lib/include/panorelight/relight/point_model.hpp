// The point-light model a relight uses for point and spot lights (pointlight.hpp
// load_point_model picks and loads it).
#pragma once
#include <string>

namespace pano {

// Nearfield: pointlight.bin's model (pointlight.hpp); Seed: the basis's tile at L = S − P times
// the falloff (Wong et al.); Auto: Nearfield when the model folder has pointlight.bin, else Seed.
// Named "auto", "nearfield" and "seed" on the command line (--point-model) and in relight.json.
enum class PointModel { Auto, Nearfield, Seed };
PointModel parse_point_model(const std::string& s);  // throws Error Usage naming --point-model
std::string point_model_name(PointModel m);

}  // namespace pano
