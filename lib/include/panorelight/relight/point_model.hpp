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

// The model a relight uses for directional lights: Basis, the folder's SH, cpca or vis model;
// Nearfield, pointlight.bin's (an orthographic shadow map). "basis" and "nearfield" on the
// command line (--directional-model).
enum class DirectionalModel { Basis, Nearfield };
// Throws Error Usage naming --directional-model.
DirectionalModel parse_directional_model(const std::string& s);
std::string directional_model_name(DirectionalModel m);

}  // namespace pano
