// The level-set obstacle: an OpenVDB FloatGrid signed distance, sampled with a cubic B-spline.
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetRebuild.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/errors.h"
#include "core/frame_pattern.h"
#include "core/vdb_file_check.h"
#include "fields/obstacles.h"

namespace windfx {

struct LevelSetObstacle::Grid {
    openvdb::FloatGrid::ConstPtr grid;
    double voxelSize = 1.0;
    openvdb::Vec3d origin;  // world position of index (0,0,0)
    // A sequence's frame: its velocity grid when it has one, its solid's bounds and points near its
    // surface (for the rigid fit), found once when the frame is read.
    openvdb::Vec3SGrid::ConstPtr velocity;
    Vec3d surfaceMin{0.0, 0.0, 0.0}, surfaceMax{0.0, 0.0, 0.0};
    std::vector<Vec3d> surfacePoints;
};

// The frames in memory: the few most recently asked for, loaded under the lock (so a frame many
// threads want at once is read once). Copies of the obstacle share it; widenBand makes a new one.
struct LevelSetObstacle::Sequence {
    static constexpr std::size_t kFramesKept = 4;
    LevelSetSequenceDef def;
    std::string gridName;
    double band = 0.0;  // m: each frame's band holds true distances this far
    mutable std::mutex mutex;
    mutable std::vector<std::pair<std::int64_t, std::shared_ptr<const Grid>>> frames;  // most recent last

    std::shared_ptr<const Grid> frame(std::int64_t f) const;
    double timeOf(std::int64_t f) const { return (double(f) - def.offset) / def.fps; }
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

// The solid's box, in index space: the active values at or inside the surface, tiles included.
openvdb::CoordBBox solidBox(const openvdb::FloatGrid& grid)
{
    openvdb::CoordBBox box;
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        if (*it > 0.0f) continue;
        if (it.isVoxelValue()) {
            box.expand(it.getCoord());
        } else {
            openvdb::CoordBBox tile;
            it.getBoundingBox(tile);
            box.expand(tile);
        }
    }
    return box;
}

}  // namespace

namespace {

// The level set `gridName` (or the first float grid) of `file`, checked, its band widened to
// `distance`; throws InputError naming the file.
openvdb::FloatGrid::Ptr readLevelSet(const std::string& file, const std::string& gridName, double distance,
                                     openvdb::Vec3SGrid::Ptr* velocity = nullptr)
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
        if (velocity) {
            for (const char* name : {"v", "vel"}) {
                if (!in.hasGrid(name)) continue;
                *velocity = openvdb::gridPtrCast<openvdb::Vec3SGrid>(in.readGrid(name));
                break;
            }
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
    const float halfWidth = static_cast<float>(distance / voxel + 3.0);
    const float background = grid->background();
    if (!(background >= halfWidth * voxel)) return openvdb::tools::levelSetRebuild(*grid, 0.0f, halfWidth, halfWidth);
    return grid;
}

// The points a rigid fit is taken over: at most this many voxel centres within half a voxel of
// the surface, spread through the grid.
constexpr std::size_t kFitPoints = 384;

std::shared_ptr<LevelSetObstacle::Grid> makeGrid(openvdb::FloatGrid::ConstPtr grid)
{
    auto g = std::make_shared<LevelSetObstacle::Grid>();
    g->grid = grid;
    g->voxelSize = grid->voxelSize()[0];
    g->origin = grid->transform().indexToWorld(openvdb::Vec3d(0, 0, 0));
    return g;
}

}  // namespace

LevelSetObstacle::LevelSetObstacle(const std::string& file, const std::string& gridName, double influence)
    : mFile(file), mGrid(makeGrid(readLevelSet(file, gridName, influence)))
{
}

std::shared_ptr<const LevelSetObstacle::Grid> LevelSetObstacle::Sequence::frame(std::int64_t f) const
{
    std::lock_guard<std::mutex> lock(mutex);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (frames[i].first != f) continue;
        std::rotate(frames.begin() + std::ptrdiff_t(i), frames.begin() + std::ptrdiff_t(i) + 1, frames.end());
        return frames.back().second;
    }
    const std::string file = frameFile(def.pattern, f);
    openvdb::Vec3SGrid::Ptr velocity;
    auto g = makeGrid(readLevelSet(file, gridName, band, &velocity));
    g->velocity = velocity;
    openvdb::CoordBBox box = solidBox(*g->grid);
    if (box.empty()) box = g->grid->evalActiveVoxelBoundingBox();
    std::vector<openvdb::Coord> near;
    const float half = float(0.5 * g->voxelSize);
    for (auto it = g->grid->cbeginValueOn(); it; ++it)
        if (it.isVoxelValue() && std::abs(*it) <= half) near.push_back(it.getCoord());
    const openvdb::Vec3d lo = g->grid->indexToWorld(box.min()), hi = g->grid->indexToWorld(box.max());
    g->surfaceMin = {lo.x(), lo.y(), lo.z()};
    g->surfaceMax = {hi.x(), hi.y(), hi.z()};
    const std::size_t stride = std::max<std::size_t>(1, (near.size() + kFitPoints - 1) / kFitPoints);
    for (std::size_t i = 0; i < near.size(); i += stride) {
        const openvdb::Vec3d p = g->grid->indexToWorld(near[i]);
        g->surfacePoints.push_back({p.x(), p.y(), p.z()});
    }
    if (frames.size() >= kFramesKept) frames.erase(frames.begin());
    frames.emplace_back(f, g);
    return g;
}

LevelSetObstacle::LevelSetObstacle(const LevelSetSequenceDef& def, const std::string& gridName, double influence)
    : mFile(def.pattern)
{
    openvdb::initialize();
    // Every frame is checked now, so a bad one stops the run before anything is written: the
    // level set is there, and a velocity grid is vec3s on the level set's voxels.
    for (std::int64_t f = def.first; f <= def.last; ++f) {
        const std::string file = frameFile(def.pattern, f);
        const std::string where = file + " (frame " + std::to_string(f) + ")";
        if (const auto why = vdbFileProblem(file)) throw InputError(where + ": cannot read the level set: " + *why);
        try {
            openvdb::io::File in(file);
            in.open();
            openvdb::GridBase::ConstPtr levelSet;
            for (auto it = in.beginName(); it != in.endName() && !levelSet; ++it) {
                if (!gridName.empty() && it.gridName() != gridName) continue;
                openvdb::GridBase::ConstPtr meta = in.readGridMetadata(it.gridName());
                if (meta->isType<openvdb::FloatGrid>() || !gridName.empty()) levelSet = meta;
            }
            if (!levelSet) {
                throw InputError(where + ": no " +
                                 (gridName.empty() ? std::string("float grid") : "grid \"" + gridName + "\"") +
                                 " in the file");
            }
            if (!levelSet->isType<openvdb::FloatGrid>())
                throw InputError(where + ": grid \"" + levelSet->getName() + "\" is not a float grid");
            for (const char* name : {"v", "vel"}) {
                if (!in.hasGrid(name)) continue;
                const openvdb::GridBase::ConstPtr v = in.readGridMetadata(name);
                if (!v->isType<openvdb::Vec3SGrid>())
                    throw InputError(where + ": the velocity grid \"" + name + "\" is not a vec3s grid");
                if (!(v->constTransform() == levelSet->constTransform())) {
                    const std::string levelSetName =
                        levelSet->getName().empty() ? "" : " \"" + levelSet->getName() + "\"";
                    throw InputError(where + ": the velocity grid \"" + name +
                                     "\" has another transform than the level set" + levelSetName);
                }
                break;
            }
            in.close();
        } catch (const openvdb::Exception& e) {
            throw InputError(where + ": cannot read the level set: " + e.what());
        }
    }
    auto sequence = std::make_shared<Sequence>();
    sequence->def = def;
    sequence->gridName = gridName;
    sequence->band = influence;
    mSequence = sequence;
    *this = at(mSequence->timeOf(def.first));
}

LevelSetObstacle::~LevelSetObstacle() = default;
LevelSetObstacle::LevelSetObstacle(const LevelSetObstacle&) = default;
LevelSetObstacle& LevelSetObstacle::operator=(const LevelSetObstacle&) = default;

namespace {

// d_f + α (d_{f+1} − d_f) for the value and every derivative: the blend is linear, so the result
// is the exact jet of the blended distance.
template <class T>
void blendJets(ScalarJetBlock<T>& d, const ScalarJetBlock<T>& next, double alpha, std::size_t n, JetOrder order)
{
    const T a = T(alpha), b = T(1.0 - alpha);
    for (std::size_t p = 0; p < n; ++p) {
        d.value[p] = b * d.value[p] + a * next.value[p];
        for (int i = 0; i < 3; ++i) d.grad[i][p] = b * d.grad[i][p] + a * next.grad[i][p];
        if (order == JetOrder::Second)
            for (int h = 0; h < 6; ++h) d.hess[h][p] = b * d.hess[h][p] + a * next.hess[h][p];
    }
}

template <class T>
void sampleBlend(const LevelSetObstacle::Grid& g, const LevelSetObstacle::Grid* next, double alpha,
                 const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& d)
{
    sampleBspline(g, x, order, d);
    if (!next || alpha == 0.0) return;
    ScalarJetBlock<T> e;
    sampleBspline(*next, x, order, e);
    blendJets(d, e, alpha, x.count, order);
}

DistanceSample sampleOne(const LevelSetObstacle::Grid& g, const Vec3d& x)
{
    ScalarJetBlock<double> d;
    sampleBspline(g, PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, d);
    return {d.value[0], {d.grad[0][0], d.grad[1][0], d.grad[2][0]}};
}

Vec3d sampleVelocity(const openvdb::Vec3SGrid& v, const Vec3d& x)
{
    const openvdb::Vec3d index = v.worldToIndex(openvdb::Vec3d(x.x, x.y, x.z));
    openvdb::Vec3s out;
    openvdb::tools::BoxSampler::sample(v.getConstAccessor(), index, out);
    return {out.x(), out.y(), out.z()};
}

}  // namespace

void LevelSetObstacle::signedDistance(const PositionBlock<float>& x, JetOrder order, ScalarJetBlock<float>& d) const
{
    sampleBlend(*mGrid, mNext.get(), mAlpha, x, order, d);
}

void LevelSetObstacle::signedDistance(const PositionBlock<double>& x, JetOrder order, ScalarJetBlock<double>& d) const
{
    sampleBlend(*mGrid, mNext.get(), mAlpha, x, order, d);
}

double LevelSetObstacle::voxelSize() const { return mGrid->voxelSize; }

void LevelSetObstacle::surfaceBounds(Vec3d& min, Vec3d& max) const
{
    if (mSequence) {
        min = mGrid->surfaceMin, max = mGrid->surfaceMax;
        if (!mNext) return;
        min = (1.0 - mAlpha) * min + mAlpha * mNext->surfaceMin;
        max = (1.0 - mAlpha) * max + mAlpha * mNext->surfaceMax;
        return;
    }
    const openvdb::CoordBBox box = solidBox(*mGrid->grid);
    if (box.empty()) return bounds(min, max);  // no voxel inside: the band is all there is
    const openvdb::Vec3d lo = mGrid->grid->indexToWorld(box.min()), hi = mGrid->grid->indexToWorld(box.max());
    min = {lo.x(), lo.y(), lo.z()};
    max = {hi.x(), hi.y(), hi.z()};
}

void LevelSetObstacle::sweptSurfaceBounds(Vec3d& min, Vec3d& max) const
{
    surfaceBounds(min, max);
    if (!mSequence) return;
    min = mGrid->surfaceMin, max = mGrid->surfaceMax;
    if (!mNext) return;
    for (int a = 0; a < 3; ++a) {
        min[a] = std::min(min[a], mNext->surfaceMin[a]);
        max[a] = std::max(max[a], mNext->surfaceMax[a]);
    }
}

void LevelSetObstacle::widenBand(double distance)
{
    if (mSequence) {
        if (mSequence->band >= distance) return;
        // Frames read from now on get the wider band; this copy's own are read again with it.
        auto wider = std::make_shared<Sequence>();
        wider->def = mSequence->def;
        wider->gridName = mSequence->gridName;
        wider->band = distance;
        mSequence = wider;
        *this = at(mTime);
        return;
    }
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

const LevelSetSequenceDef* LevelSetObstacle::sequence() const { return mSequence ? &mSequence->def : nullptr; }

LevelSetObstacle LevelSetObstacle::at(double time) const
{
    if (!mSequence) return *this;
    const LevelSetSequenceDef& def = mSequence->def;
    LevelSetObstacle shape = *this;
    shape.mTime = time;
    shape.mNext.reset();
    shape.mAlpha = 0.0, shape.mRate = 0.0;
    const double u = time * def.fps + def.offset;  // the source frame, fractional
    if (!(u > double(def.first))) {
        shape.mGrid = mSequence->frame(def.first);  // held before the first frame
    } else if (!(u < double(def.last))) {
        shape.mGrid = mSequence->frame(def.last);  // and after the last
    } else {
        const std::int64_t f = std::min(def.last - 1, static_cast<std::int64_t>(std::floor(u)));
        shape.mGrid = mSequence->frame(f);
        shape.mNext = mSequence->frame(f + 1);
        shape.mAlpha = std::clamp(u - double(f), 0.0, 1.0);
        shape.mRate = def.fps;
    }
    return shape;
}

std::vector<double> LevelSetObstacle::frameTimesBetween(double t0, double t1) const
{
    std::vector<double> times;
    if (!mSequence) return times;
    const LevelSetSequenceDef& def = mSequence->def;
    const double lo = std::min(t0, t1), hi = std::max(t0, t1);
    const double u0 = lo * def.fps + def.offset;
    std::int64_t f = std::max(def.first, static_cast<std::int64_t>(std::floor(u0)));
    for (; f <= def.last; ++f) {
        const double t = mSequence->timeOf(f);
        if (t >= hi) break;
        if (t > lo) times.push_back(t);
    }
    return times;
}

Vec3d LevelSetObstacle::surfaceVelocity(const Vec3d& x) const
{
    if (!mSequence || !mNext || mRate == 0.0) return {0.0, 0.0, 0.0};
    if (mGrid->velocity && mNext->velocity)
        return (1.0 - mAlpha) * sampleVelocity(*mGrid->velocity, x) + mAlpha * sampleVelocity(*mNext->velocity, x);
    // The zero set of d(x, t) moves along ∇d at −(∂d/∂t)/|∇d|; ∂d/∂t = (d_{f+1} − d_f) dα/dt.
    const DistanceSample a = sampleOne(*mGrid, x), b = sampleOne(*mNext, x);
    const Vec3d g = (1.0 - mAlpha) * a.gradient + mAlpha * b.gradient;
    const double g2 = dot(g, g);
    if (!(g2 > 1e-12)) return {0.0, 0.0, 0.0};
    return (-(b.distance - a.distance) * mRate / g2) * g;
}

LevelSetObstacle::RigidFit LevelSetObstacle::fitRigidMotion() const
{
    RigidFit fit;
    if (!mSequence || !mNext || mRate == 0.0 || mGrid->surfacePoints.empty()) return fit;
    // The frame's points near its surface, taken onto the blended surface by Newton's method.
    std::vector<Vec3d> points, normals;
    for (Vec3d p : mGrid->surfacePoints) {
        DistanceSample d{0.0, {0.0, 0.0, 0.0}};
        for (int step = 0; step < 3; ++step) {
            ScalarJetBlock<double> jet;
            signedDistance(PositionBlock<double>{&p.x, &p.y, &p.z, 1}, JetOrder::First, jet);
            d = {jet.value[0], {jet.grad[0][0], jet.grad[1][0], jet.grad[2][0]}};
            const double g2 = dot(d.gradient, d.gradient);
            if (!(g2 > 1e-12)) break;
            p = p - (d.distance / g2) * d.gradient;
        }
        const double g = length(d.gradient);
        if (!(g > 1e-6)) continue;
        points.push_back(p);
        normals.push_back((1.0 / g) * d.gradient);
    }
    if (points.empty()) return fit;
    Vec3d centre{0.0, 0.0, 0.0};
    for (const Vec3d& p : points) centre = centre + p;
    centre = (1.0 / double(points.size())) * centre;
    double spread = 0.0;
    for (const Vec3d& p : points) spread += dot(p - centre, p - centre);
    const double L = std::max(std::sqrt(spread / double(points.size())), mGrid->voxelSize);
    // Unknowns V and L ω (one scale): each row says e·(V + ω × r) = e·v, i.e. [eᵀ, (r × e)ᵀ/L].
    const bool full = mGrid->velocity && mNext->velocity;
    Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    auto row = [&](const Vec3d& e, const Vec3d& r, double target) {
        const Vec3d re = (1.0 / L) * cross(r, e);
        const Eigen::Matrix<double, 6, 1> a(e.x, e.y, e.z, re.x, re.y, re.z);
        M += a * a.transpose();
        rhs += target * a;
    };
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3d v = surfaceVelocity(points[i]), r = points[i] - centre;
        if (full) {
            for (int axis = 0; axis < 3; ++axis) {
                Vec3d e{0.0, 0.0, 0.0};
                e[axis] = 1.0;
                row(e, r, v[axis]);
            }
        } else {
            row(normals[i], r, dot(v, normals[i]));  // only the normal speed is known
        }
    }
    // A turn the surface cannot show (a sphere's about its centre) is damped to zero rather than
    // fitted to rounding; one it does show is biased by about a thousandth.
    const double n = double(points.size());
    for (int k = 0; k < 3; ++k) M(k, k) += 1e-12 * n, M(k + 3, k + 3) += 1e-3 * n;
    const Eigen::Matrix<double, 6, 1> x = M.ldlt().solve(rhs);
    fit.centre = centre;
    fit.velocity = {x(0), x(1), x(2)};
    fit.spin = (1.0 / L) * Vec3d{x(3), x(4), x(5)};
    return fit;
}

}  // namespace windfx
