// pano-scenegen — procedural textures of the courtyard scene (courtyard.cpp). Same
// conventions as textures.hpp: 8-bit sRGB colour, linear alpha, row 0 at the top (glTF v = 0).
#pragma once
#include "textures.hpp"

namespace scenegen {

// Grey granite paving slabs in running bond (8 courses x 4 slabs per tile).
Texture8 paving_texture(int size);
// White marble with grey veins.
Texture8 marble_texture(int size);
// Deep red lacquer with brush streaks and fine cracks.
Texture8 lacquer_texture(int size);
// Neutral glazed roof tiles: 4 tube columns across u, 4 courses down v (tinted by the material).
Texture8 roof_tiles_texture(int size);
// Painted beam decoration: blue and green bands along u with gold and white stripes.
Texture8 painted_texture(int size);
// RGBA cluster of pointed leaves (alpha 255) on a transparent background, for leaf cards.
Texture8 leaf_cluster_texture(int size);

}  // namespace scenegen
