#pragma once
// The CLI commands. Each returns the process exit code; errors are thrown as InputError
// (exit 2) or RuntimeError (exit 1) and reported by main().
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace windfx::cli {

struct RunOptions {
    std::string preset;
    std::vector<std::string> sets;  // --set key.path=value overrides of the preset, in order
    std::string out;                // pattern with ####; empty = cache/<preset>.####.vdb
    std::string frames;             // "A-B" or "A"; empty = the preset's frames
    int threads = 0;                // 0 = all cores
    std::optional<std::int64_t> seed;
    std::optional<double> particleScale;
    std::string up;        // "y" or "z"; empty = the preset's [cache] up_axis
    bool resume = false;   // continue from the cache's resume state
    bool density = false;  // also write the smoke and dust as a fog volume per frame
    bool wind = false;     // also write the wind as a vel grid per frame
    std::string shard;     // "R/N": simulate and write only shard R of N (part files); empty = the whole run
    std::string mpiFrames = "merged";  // under mpirun: "merged" frames or the ranks' "parts"
    bool lowMemory = false;            // write each frame from the particles themselves, the simulation waiting
    bool json = false;                 // a machine-readable summary on stdout at the end
    bool quiet = false;
};
int runCommand(const RunOptions& options);
/// "A-B" or "A" of --frames; throws InputError unless 1 <= A <= B <= 10⁶.
std::pair<std::int64_t, std::int64_t> parseFrameRange(const std::string& text);

struct MergeOptions {
    std::string pattern;       // the run's --out
    std::string frames;        // "A-B" or "A"; empty = every frame with part files
    bool removeParts = false;  // delete each frame's parts once its merged frame is in place
    bool json = false;
    bool quiet = false;
};
int mergeCommand(const MergeOptions& options);

struct PresetsOptions {
    std::string name;  // empty = list them
};
int presetsCommand(const PresetsOptions& options);

struct InspectOptions {
    std::string path;    // a .vdb file, or a folder of them
    bool check = false;  // validate the cache (cache_check.h); exit 1 when it has problems
    bool json = false;
};
int inspectCommand(const InspectOptions& options);

struct VerifyCommandOptions {
    std::string preset;
    std::vector<std::string> sets;
    std::optional<std::int64_t> frame;  // default: the preset's first frame
    int resolution = 32;
    bool json = false;
};
/// Exit 0 when every check passes, 1 when one fails.
int verifyCommand(const VerifyCommandOptions& options);

struct FieldOptions {
    std::string preset;
    std::vector<std::string> sets;
    std::int64_t frame = 1;
    std::string out;
    double voxelSize = 0.0;  // 0 = the domain's longest side / 64
    bool quiet = false;
};
int fieldCommand(const FieldOptions& options);

struct SchemesOptions {
    bool json = false;
    double newmarkBeta = 0.25;  // the newmark row's parameters
    double newmarkGamma = 0.5;
};
int schemesCommand(const SchemesOptions& options);

struct PreviewOptions {
    std::string input;                  // a preset (name or .toml) or a .vdb frame
    std::vector<std::string> sets;      // presets only
    std::string out;                    // the .png to write
    std::optional<std::int64_t> frame;  // presets only; default: the scene's last frame
    std::string view = "perspective";   // perspective, front, side or top
    std::string size = "960x540";       // WxH, px
    bool quiet = false;
};
int previewCommand(const PreviewOptions& options);

}  // namespace windfx::cli
