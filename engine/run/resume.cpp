#include "engine/run/resume.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <vector>

#include "core/atomic_file.h"
#include "core/digest.h"
#include "core/errors.h"
#include "core/version.h"
#include "engine/cache/frame_path.h"

namespace windfx {

std::uint64_t runFingerprint(const SceneDef& scene, const FrameOutputs& outputs)
{
    Digest d;
    d.add(kEngineVersion).add("\n");
    for (const std::string& pattern : outputs.framePatterns()) d.add(pattern).add("\n");
    d.addValue(scene.presetDigest).addValue(scene.simulation.seed).addValue(scene.particleScale);
    d.addValue(static_cast<int>(scene.cache.upAxis));
    return d.value();
}

void removeStaleTemporaries(const FrameOutputs& outputs, std::int64_t first, std::int64_t last)
{
    const std::vector<std::string> patterns = outputs.framePatterns();
    std::set<std::filesystem::path> folders{outputs.state.parent_path()};
    for (const std::string& pattern : patterns)
        for (std::int64_t f = first; f <= last && folders.size() < 100000; ++f)
            folders.insert(std::filesystem::path(expandFramePattern(pattern, f)).parent_path());
    const std::string stateName = outputs.state.filename().string();
    for (const std::filesystem::path& folder : folders) {
        std::error_code ec;
        for (const auto& entry : std::filesystem::directory_iterator(folder.empty() ? "." : folder, ec)) {
            const std::string name = entry.path().filename().string();
            if (!isTemporaryName(name)) continue;
            const std::string original = name.substr(1, name.rfind(".tmp-") - 1);
            const bool ours = std::any_of(patterns.begin(), patterns.end(), [&](const std::string& pattern) {
                return matchesFramePattern(pattern, original);
            });
            if (ours || original == stateName) {
                std::error_code ignored;
                std::filesystem::remove(entry.path(), ignored);
            }
        }
    }
}

std::optional<SavedRun> stateToResume(const FrameOutputs& outputs, std::int64_t firstFrame,
                                      const std::string& mergedPattern)
{
    std::error_code ec;
    if (!std::filesystem::exists(outputs.state, ec)) return std::nullopt;
    SavedRun saved = readStateFile(outputs.state, outputs.fingerprint);
    const SimulationState& state = saved.state;
    if (firstFrame < saved.firstFrame || firstFrame > state.frame + 1) {
        // Frames outside the saved run's were never written by it (or would leave a gap).
        throw InputError("--frames: the resume state " + outputs.state.string() + " continues frames " +
                         std::to_string(saved.firstFrame) + "-" + std::to_string(state.frame) +
                         "; resume with a first frame in " + std::to_string(saved.firstFrame) + "-" +
                         std::to_string(state.frame + 1) + ", or run without --resume to start again");
    }
    for (const std::string& pattern : outputs.framePatterns()) {
        for (std::int64_t f = saved.firstFrame; f <= state.frame; ++f) {
            const std::string frame = expandFramePattern(pattern, f);
            // A shard's part may already be merged into the whole frame (mpirun, merged frames).
            const bool merged = pattern == outputs.points && !mergedPattern.empty() &&
                                std::filesystem::is_regular_file(expandFramePattern(mergedPattern, f), ec);
            if (!merged && !std::filesystem::is_regular_file(frame, ec)) {
                throw InputError(frame + ": missing, although the resume state " + outputs.state.string() +
                                 " is at frame " + std::to_string(state.frame) +
                                 "; run without --resume to start again");
            }
        }
    }
    return saved;
}

}  // namespace windfx
