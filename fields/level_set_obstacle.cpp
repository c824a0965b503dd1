// The level-set obstacle: an OpenVDB FloatGrid signed distance, sampled with a cubic B-spline.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetRebuild.h>

#include <cmath>

#include "core/errors.h"
#include "core/vdb_file_check.h"
#include "fields/obstacles.h"

namespace windfx {

struct LevelSetObstacle::Grid {
    openvdb::FloatGrid::ConstPtr grid;
    double voxelSize = 1.0;
    openvdb::Vec3d origin;  // world position of index (0,0,0)
};

namespace {

// Uniform cubic B-spline weights and derivatives for the four samples i−1 … i+2 at fraction t.
struct Bspline {
    double b[4], db[4], ddb[4];
    explicit Bspline(double t)
    {
        const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
        b[0] = s * s * s / 6.0, b[1] = (3 * t3 - 6 * t2 + 4) / 6.0, b[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6.0,
        b[3] = t3 / 6.0;
        db[0] = -0.5 * s * s, db[1] = 1.5 * t2 - 2 * t, db[2] = -1.5 * t2 + t + 0.5, db[3] = 0.5 * t2;
        ddb[0] = s, ddb[1] = 3 * t - 2, ddb[2] = 1 - 3 * t, ddb[3] = t;
    }
};

template <class T>
void sampleBspline(const LevelSetObstacle::Grid& g, const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d)
{
    openvdb::FloatGrid::ConstAccessor accessor = g.grid->getConstAccessor();
    const double inv = 1.0 / g.voxelSize;
    for (std::size_t p = 0; p < x.count; ++p) {
        const double u[3] = {(double(x.x[p]) - g.origin.x()) * inv, (double(x.y[p]) - g.origin.y()) * inv,
                             (double(x.z[p]) - g.origin.z()) * inv};
        int base[3];
        double t[3];
        for (int a = 0; a < 3; ++a) {
            const double f = std::floor(u[a]);
            base[a] = static_cast<int>(f) - 1;
            t[a] = u[a] - f;
        }
        const Bspline bx(t[0]), by(t[1]), bz(t[2]);
        double v = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hyy = 0, hzz = 0, hxy = 0, hxz = 0, hyz = 0;
        for (int i = 0; i < 4; ++i) {
            for (int j = 0; j < 4; ++j) {
                double rowV = 0, rowDz = 0, rowDDz = 0;
                for (int k = 0; k < 4; ++k) {
                    const double sample = accessor.getValue(openvdb::Coord(base[0] + i, base[1] + j, base[2] + k));
                    rowV += bz.b[k] * sample, rowDz += bz.db[k] * sample, rowDDz += bz.ddb[k] * sample;
                }
                const double wx = bx.b[i], wy = by.b[j], dx = bx.db[i], dy = by.db[j];
                v += wx * wy * rowV;
                gx += dx * wy * rowV, gy += wx * dy * rowV, gz += wx * wy * rowDz;
                if (order == JetOrder::Second) {
                    hxx += bx.ddb[i] * wy * rowV, hyy += wx * by.ddb[j] * rowV, hzz += wx * wy * rowDDz;
                    hxy += dx * dy * rowV, hxz += dx * wy * rowDz, hyz += wx * dy * rowDz;
                }
            }
        }
        d.value[p] = T(v);
        d.grad[0][p] = T(gx * inv), d.grad[1][p] = T(gy * inv), d.grad[2][p] = T(gz * inv);
        const double i2 = inv * inv;
        d.hess[0][p] = T(hxx * i2), d.hess[1][p] = T(hyy * i2), d.hess[2][p] = T(hzz * i2);
        d.hess[3][p] = T(hxy * i2), d.hess[4][p] = T(hxz * i2), d.hess[5][p] = T(hyz * i2);
    }
}

}  // namespace

LevelSetObstacle::LevelSetObstacle(const std::string& file, const std::string& gridName, double influence) : mFile(file)
{
    openvdb::initialize();
    // Checked before OpenVDB reads it: a damaged file is refused in bounded time and memory.
    if (const auto why = vdbFileProblem(file, gridName.empty() ? std::vector<std::string>{} : std::vector{gridName}))
        throw InputError(file + ": cannot read the level set: " + *why);
    openvdb::GridBase::Ptr base;
    try {
        openvdb::io::File in(file);
        in.open(false);
        if (gridName.empty()) {
            for (auto it = in.beginName(); it != in.endName(); ++it) {
                openvdb::GridBase::Ptr candidate = in.readGrid(it.gridName());
                if (candidate->isType<openvdb::FloatGrid>()) {
                    base = candidate;
                    break;
                }
            }
        } else if (in.hasGrid(gridName)) {
            base = in.readGrid(gridName);
        }
        in.close();
    } catch (const openvdb::Exception& e) {
        throw InputError(file + ": cannot read the level set: " + e.what());
    }
    if (!base) {
        throw InputError(file + ": no " + (gridName.empty() ? std::string("float grid") : "grid \"" + gridName + "\"") +
                         " in the file");
    }
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid) throw InputError(file + ": grid \"" + base->getName() + "\" is not a float grid");
    if (!grid->transform().isLinear() || !grid->hasUniformVoxels()) {
        throw InputError(file + ": the level set needs a linear transform with cubic voxels");
    }
    const double voxel = grid->voxelSize()[0];
    // Widen the narrow band so the ramp sees a true distance across its whole width, plus the
    // B-spline's reach of two voxels.
    const float halfWidth = static_cast<float>(influence / voxel + 3.0);
    const float background = grid->background();
    openvdb::FloatGrid::Ptr widened = grid;
    if (!(background >= halfWidth * voxel)) {
        widened = openvdb::tools::levelSetRebuild(*grid, 0.0f, halfWidth, halfWidth);
    }
    auto g = std::make_shared<Grid>();
    g->grid = widened;
    g->voxelSize = voxel;
    g->origin = widened->transform().indexToWorld(openvdb::Vec3d(0, 0, 0));
    mGrid = g;
}

LevelSetObstacle::~LevelSetObstacle() = default;
LevelSetObstacle::LevelSetObstacle(const LevelSetObstacle&) = default;
LevelSetObstacle& LevelSetObstacle::operator=(const LevelSetObstacle&) = default;

void LevelSetObstacle::signedDistance(const PositionBlock<float>& x, JetOrder order, ScalarJetBlock<float>& d) const
{
    sampleBspline(*mGrid, x, order, d);
}

void LevelSetObstacle::signedDistance(const PositionBlock<double>& x, JetOrder order, ScalarJetBlock<double>& d) const
{
    sampleBspline(*mGrid, x, order, d);
}

double LevelSetObstacle::voxelSize() const { return mGrid->voxelSize; }

void LevelSetObstacle::surfaceBounds(Vec3d& min, Vec3d& max) const
{
    openvdb::CoordBBox box;
    for (auto it = mGrid->grid->cbeginValueOn(); it; ++it) {
        if (*it > 0.0f) continue;
        if (it.isVoxelValue()) {
            box.expand(it.getCoord());
        } else {
            openvdb::CoordBBox tile;
            it.getBoundingBox(tile);
            box.expand(tile);
        }
    }
    if (box.empty()) return bounds(min, max);  // no voxel inside: the band is all there is
    const openvdb::Vec3d lo = mGrid->grid->indexToWorld(box.min()), hi = mGrid->grid->indexToWorld(box.max());
    min = {lo.x(), lo.y(), lo.z()};
    max = {hi.x(), hi.y(), hi.z()};
}

void LevelSetObstacle::widenBand(double distance)
{
    const double voxel = mGrid->voxelSize;
    const float halfWidth = static_cast<float>(distance / voxel + 3.0);
    if (mGrid->grid->background() >= halfWidth * voxel) return;
    auto g = std::make_shared<Grid>(*mGrid);
    g->grid = openvdb::tools::levelSetRebuild(*mGrid->grid, 0.0f, halfWidth, halfWidth);
    g->origin = g->grid->transform().indexToWorld(openvdb::Vec3d(0, 0, 0));
    mGrid = g;
}

void LevelSetObstacle::bounds(Vec3d& min, Vec3d& max) const
{
    const openvdb::CoordBBox box = mGrid->grid->evalActiveVoxelBoundingBox();
    const openvdb::Vec3d lo = mGrid->grid->indexToWorld(box.min()), hi = mGrid->grid->indexToWorld(box.max());
    min = {lo.x(), lo.y(), lo.z()};
    max = {hi.x(), hi.y(), hi.z()};
}

}  // namespace windfx
