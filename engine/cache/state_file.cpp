#include "engine/cache/state_file.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <type_traits>
#include <vector>

#include "core/atomic_file.h"
#include "core/digest.h"
#include "core/errors.h"

namespace windfx {

static_assert(std::endian::native == std::endian::little, "the state file layout is little-endian");

namespace {

constexpr char kMagic[8] = {'W', 'F', 'X', 'S', 'T', 'A', 'T', 'E'};
constexpr std::uint32_t kVersion = 3;          // 2: cohorts; 3: hits per obstacle
constexpr std::uint16_t kNoEmitterColumn = 4;  // a population's column flags, bit 2

// Everything written goes through the digest too.
class StateWriter {
public:
    explicit StateWriter(std::ostream& os) : mOs(os) {}
    void bytes(const void* data, std::size_t n)
    {
        mOs.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
        mDigest.add(data, n);
    }
    template <class T>
    void value(const T& v)
    {
        bytes(&v, sizeof(T));
    }
    template <class T, class A>
    void column(const std::vector<T, A>& values)
    {
        if (!values.empty()) bytes(values.data(), values.size() * sizeof(T));
    }
    void finish()
    {
        const std::uint64_t digest = mDigest.value();
        mOs.write(reinterpret_cast<const char*>(&digest), sizeof digest);
    }

private:
    std::ostream& mOs;
    Digest mDigest;
};

class StateReader {
public:
    StateReader(const char* data, std::size_t size, std::string file) : mData(data), mSize(size), mFile(std::move(file))
    {
    }
    void bytes(void* out, std::size_t n)
    {
        if (n > mSize - mAt) fail("truncated");
        if (n > 0) std::memcpy(out, mData + mAt, n);
        mAt += n;
    }
    template <class T>
    T value()
    {
        T v;
        bytes(&v, sizeof(T));
        return v;
    }
    // A count of items of `itemBytes` each that must fit in what is left.
    std::uint64_t count(std::size_t itemBytes)
    {
        const auto n = value<std::uint64_t>();
        if (itemBytes > 0 && n > (mSize - mAt) / itemBytes) fail("truncated");
        return n;
    }
    template <class T, class A>
    void column(std::vector<T, A>& values)
    {
        if (!values.empty()) bytes(values.data(), values.size() * sizeof(T));
    }
    [[noreturn]] void fail(const std::string& what) const
    {
        throw InputError(mFile + ": not a usable windfx resume state (" + what + ")");
    }
    bool atEnd() const { return mAt == mSize; }

private:
    const char* mData;
    std::size_t mSize;
    std::string mFile;
    std::size_t mAt = 0;
};

}  // namespace

std::filesystem::path stateFilePath(const std::string& pattern)
{
    const std::filesystem::path p(pattern);
    std::filesystem::path folder = p.parent_path();
    while (folder.string().find('#') != std::string::npos) folder = folder.parent_path();
    std::string name(1, '.');  // appended, not "." + …: g++ 12 warns falsely (-Wrestrict) on that
    for (const char c : p.lexically_relative(folder).generic_string()) name += c == '/' ? '_' : c;
    name += ".state";
    return folder / name;
}

void writeStateFile(const std::filesystem::path& path, const SimulationState& state, std::int64_t firstFrame,
                    std::uint64_t fingerprint)
{
    stageStateFile(path, state, firstFrame, fingerprint)->commit();
}

std::unique_ptr<StagedFile> stageStateFile(const std::filesystem::path& path, const SimulationState& state,
                                           std::int64_t firstFrame, std::uint64_t fingerprint)
{
    return std::make_unique<StagedFile>(path, [&](std::ostream& os) {
        StateWriter w(os);
        w.bytes(kMagic, sizeof kMagic);
        w.value(kVersion);
        w.value(std::uint32_t(0));
        w.value(fingerprint);
        w.value(firstFrame);
        w.value(state.frame);
        w.value(state.time);
        w.value(state.collisions);
        w.value(static_cast<std::uint32_t>(state.hitsPerObstacle.size()));
        w.column(state.hitsPerObstacle);
        const DeathCounts& d = state.deaths;
        for (std::uint64_t c : {d.age, d.outside, d.nonFinite, d.collision, d.dropped}) w.value(c);
        w.value(state.cohorts);
        w.value(state.shard.rank);
        w.value(state.shard.count);
        w.value(static_cast<std::uint32_t>(state.populations.size()));
        for (const PopulationState& p : state.populations) {
            w.value(static_cast<std::uint32_t>(p.kind));
            w.value(std::uint8_t(p.tracksDrift()));
            w.value(std::uint8_t(p.tracksRotation()));
            // Bit 0: the pscale and colour columns are not stored, the simulation finds them from
            // the ids (ParticleAppearance); clear (every state before): they follow `life`.
            // Bit 1: the velocity columns are not stored, v is the wind at P (smoke, wind_velocity.h);
            // clear (every state before): they follow P.
            // Bit 2: no emitter column, the ids name the emitters (always set now); clear (every
            // state before): a column of each particle's emitter follows `id`.
            w.value(std::uint16_t((p.keepsAppearance() ? 0 : 1) | (p.keepsVelocity() ? 0 : 2) | kNoEmitterColumn));
            w.value(static_cast<std::uint64_t>(p.cohorts.size()));
            for (const CohortState& c : p.cohorts) {
                w.value(c.cohort);
                w.value(c.count);
                w.value(static_cast<std::uint64_t>(c.born.size()));
                w.column(c.born);
                w.value(c.previousStep);
                w.value(static_cast<std::uint64_t>(c.integrator.size()));
                w.column(c.integrator);
            }
            w.value(static_cast<std::uint64_t>(p.size()));
            // Not the hit columns: they are the frame's, cleared before the next (Simulation::advance).
            // A column is every set's, one after the other (a lent state's are the cohorts').
            const std::vector<const ParticleSet*> sets = p.sets();
            ParticleSet::Columns columns = sets.front()->columns();
            columns.hits = false;
            ParticleSet::forEachColumnMember(columns, [&](auto member) {
                for (const ParticleSet* s : sets) w.column(s->*member);
            });
        }
        w.finish();
    });
}

SavedRun readStateFile(const std::filesystem::path& path, std::uint64_t fingerprint)
{
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw InputError(path.string() + ": cannot read the resume state");
    std::vector<char> data(static_cast<std::size_t>(in.tellg()));
    in.seekg(0);
    if (!in.read(data.data(), static_cast<std::streamsize>(data.size())))
        throw InputError(path.string() + ": cannot read the resume state");

    const std::string file = path.string();
    if (data.size() < sizeof kMagic + 8 || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
        throw InputError(file + ": not a windfx resume state");
    std::uint64_t stored;
    std::memcpy(&stored, data.data() + data.size() - 8, 8);
    if (Digest().add(data.data(), data.size() - 8).value() != stored)
        throw InputError(file + ": the resume state is corrupt (its checksum does not match)");
    StateReader r(data.data(), data.size() - 8, file);
    char magic[8];
    r.bytes(magic, sizeof magic);
    if (r.value<std::uint32_t>() != kVersion) r.fail("written by another version of windfx");
    r.value<std::uint32_t>();
    if (r.value<std::uint64_t>() != fingerprint) {
        throw InputError(file +
                         ": the cache was made by a different command (preset, --set, seed, particle scale, output or "
                         "cache options changed); run without --resume to start again");
    }
    SavedRun saved;
    saved.firstFrame = r.value<std::int64_t>();
    SimulationState& state = saved.state;
    state.frame = r.value<std::int64_t>();
    state.time = r.value<double>();
    state.collisions = r.value<std::uint64_t>();
    const auto obstacles = r.value<std::uint32_t>();
    if (obstacles > 1u << 16) r.fail("bad obstacle count");
    state.hitsPerObstacle.resize(obstacles);
    r.column(state.hitsPerObstacle);
    DeathCounts& d = state.deaths;
    for (std::uint64_t* c : {&d.age, &d.outside, &d.nonFinite, &d.collision, &d.dropped}) *c = r.value<std::uint64_t>();
    state.cohorts = r.value<std::uint32_t>();
    state.shard.rank = r.value<std::uint32_t>();
    state.shard.count = r.value<std::uint32_t>();
    if (state.cohorts == 0 || state.shard.count == 0 || state.shard.rank >= state.shard.count)
        r.fail("bad cohorts or shard");
    const auto populations = r.value<std::uint32_t>();
    if (populations > 3) r.fail("bad population count");
    for (std::uint32_t i = 0; i < populations; ++i) {
        const auto kind = r.value<std::uint32_t>();
        if (kind > static_cast<std::uint32_t>(ParticleKind::Leaves)) r.fail("bad particle kind");
        const bool drift = r.value<std::uint8_t>() != 0, rotation = r.value<std::uint8_t>() != 0;
        const auto columns = r.value<std::uint16_t>();
        if (columns > 7) r.fail("bad particle columns");
        PopulationState& p = state.populations.emplace_back();
        p.kind = static_cast<ParticleKind>(kind);
        const std::uint64_t cohorts = r.value<std::uint64_t>();
        if (cohorts > state.cohorts) r.fail("bad cohort count");
        for (std::uint64_t c = 0; c < cohorts; ++c) {
            CohortState& part = p.cohorts.emplace_back();
            part.cohort = r.value<std::uint32_t>();
            part.count = r.value<std::uint64_t>();
            part.born.resize(r.count(sizeof(std::uint64_t)));
            r.column(part.born);
            part.previousStep = r.value<double>();
            part.integrator.resize(r.count(sizeof(std::uint64_t)));
            r.column(part.integrator);
        }
        p.particles = ParticleSet(drift, rotation, false, (columns & 1) == 0);
        if (columns & 2) p.particles.findVelocityFromWind({});  // the simulation knows its wind
        p.particles.resize(r.count(sizeof(float)));
        ParticleSet& set = p.particles;
        set.forEachColumn([&](auto& column) {
            r.column(column);
            if constexpr (std::is_same_v<std::decay_t<decltype(column)>, Column<std::int64_t>>) {
                if ((columns & kNoEmitterColumn) != 0) return;
                // An older state's emitter column: the ids say the same, or the state is damaged.
                Column<std::uint16_t> emitters(set.size());
                r.column(emitters);
                for (std::size_t k = 0; k < emitters.size(); ++k)
                    if (emitters[k] != set.emitterAt(k)) r.fail("an emitter column that does not match its ids");
            }
        });
    }
    if (!r.atEnd()) r.fail("unexpected bytes at the end");
    if (saved.firstFrame > state.frame) r.fail("its first frame is after its last");
    return saved;
}

}  // namespace windfx
