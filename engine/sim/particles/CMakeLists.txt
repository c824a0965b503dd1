# windfx_particles: the particles as columns (ParticleSet), their kinds and orientations, and what
# acts on every kind alike: the attractor and spring forces, and collisions with the obstacles.
add_library(windfx_particles STATIC
  collisions.cpp
  forces.cpp
  particle_set.cpp
)
target_link_libraries(windfx_particles PUBLIC windfx_schemes windfx_fields windfx_emitters TBB::tbb)
