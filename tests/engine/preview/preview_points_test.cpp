#include "engine/preview/preview_points.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/scene/scene.h"
#include "engine/sim/particles/particle_set.h"
#include "engine/sim/simulation.h"

namespace windfx {
namespace {

TEST(PreviewPoints, ASimulationsPopulationsKeepTheirKinds)
{
    Simulation simulation(parseScene("[scene]\nframes = [1, 2]\n[[emitter]]\nkind = \"dust\"\nrate = 240\n"
                                     "[[emitter]]\nkind = \"smoke\"\nrate = 480\ncolor = [0.2, 0.4, 0.6]\n",
                                     "test.toml", "test")
                              .simulation);
    simulation.advanceFrame();
    simulation.advanceFrame();
    const PreviewPoints points = previewPointsOf(simulation);
    ASSERT_EQ(points.size(), simulation.particleCount());
    const ParticleSet& smoke = simulation.particles(ParticleKind::Smoke);
    const ParticleSet& dust = simulation.particles(ParticleKind::Dust);
    ASSERT_GT(smoke.size(), 0u);
    ASSERT_GT(dust.size(), 0u);
    // Populations in kind order: smoke first, then dust.
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool isSmoke = i < smoke.size();
        const ParticleSet& set = isSmoke ? smoke : dust;
        const std::size_t k = isSmoke ? i : i - smoke.size();
        EXPECT_EQ(points.kind[i], isSmoke ? PreviewKind::Smoke : PreviewKind::Dust) << i;
        EXPECT_EQ(points.x[i], set.px[k]);
        EXPECT_EQ(points.z[i], set.pz[k]);
        EXPECT_EQ(points.radius[i], set.pscaleAt(k));
        EXPECT_EQ(points.b[i], set.colourAt(k).z);
    }
    EXPECT_FALSE(points.hasNormals());
}

TEST(PreviewPoints, OrientationColumnsBecomeDiscNormals)
{
    ParticleSet set;
    set.resize(2);
    // Quaternions (w, x, y, z): 90° about y turns z into +x; 180° about x turns it into −z.
    const float h = std::sqrt(0.5f);
    const std::vector<float> qw{h, 0}, qx{0, 1}, qy{h, 0}, qz{0, 0};
    PreviewPoints points;
    points.push(0, 0, 0, 1, 1, 1, 0.1f, PreviewKind::Smoke);  // an earlier point without a normal
    const OrientationColumns orientation{qw, qx, qy, qz};
    appendParticles(points, set, PreviewKind::Leaves, &orientation);
    ASSERT_EQ(points.size(), 3u);
    ASSERT_TRUE(points.hasNormals());
    EXPECT_EQ(points.nz[0], 0.0f) << "no orientation: (0, 0, 0)";
    EXPECT_NEAR(points.nx[1], 1.0f, 1e-6);
    EXPECT_NEAR(points.nz[1], 0.0f, 1e-6);
    EXPECT_NEAR(points.nz[2], -1.0f, 1e-6);
    EXPECT_EQ(points.kind[2], PreviewKind::Leaves);
}

}  // namespace
}  // namespace windfx
