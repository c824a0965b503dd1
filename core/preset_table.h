#pragma once
// Reading a preset (TOML) table with validation. Every value is read through one of these
// calls, which check its type and range and remember the key as known; finish() then rejects
// any key nobody asked for, suggesting the nearest known one. Every error names the file,
// line, column and full key path, e.g.
//   smoke.toml:12:3: wind.curl_noise[0].octaves: expected an integer in [1, 12], got 40
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.h"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace windfx {

/// An allowed closed interval for a number; infinite ends are open-ended.
struct Range {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minExclusive = false;  // (min, max] instead of [min, max]

    static constexpr Range atLeast(double lo) { return {lo}; }
    static constexpr Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true}; }
    static constexpr Range between(double lo, double hi) { return {lo, hi}; }
    bool contains(double v) const;
    /// "a number in [0, 1]", "a number > 0", "a finite number", …
    std::string describe() const;
};

/// What a parser falls back to and accepts for one key, as a PresetKeyLog records it: the facts
/// docs/PRESETS.md's default and range cells are checked against.
struct PresetKeyFacts {
    std::vector<double> fallback;      // a number or integer (one value), a vec3 (three), a pair (two)
    std::optional<Range> range;        // of a number, an integer, each element of a vec3 or pair
    std::string fallbackText;          // a string, a choice, a boolean ("true", "false")
    std::vector<std::string> choices;  // a choice's allowed strings
};

class PresetTable {
public:
    /// `file` names the source for messages; `path` is this table's key path ("" at the root).
    PresetTable(const toml::table& table, std::string file, std::string path);

    double number(std::string_view key, double fallback, Range range) const;
    std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t min, std::int64_t max) const;
    bool boolean(std::string_view key, bool fallback) const;
    std::string string(std::string_view key, std::string fallback) const;
    /// A string that must be one of `choices`.
    std::string choice(std::string_view key, std::string fallback, const std::vector<std::string>& choices) const;
    /// A three-element array of numbers, each within `range`.
    Vec3d vec3(std::string_view key, Vec3d fallback, Range range = {}) const;
    /// A two-element array of integers [a, b] with min <= a <= b <= max.
    std::pair<std::int64_t, std::int64_t> integerPair(std::string_view key,
                                                      std::pair<std::int64_t, std::int64_t> fallback, std::int64_t min,
                                                      std::int64_t max) const;

    /// An array of two-number arrays [[a, b], …], each a within `first` and b within `second`;
    /// empty when the key is absent.
    std::vector<std::pair<double, double>> numberPairs(std::string_view key, Range first, Range second) const;

    /// One key of a keyframed vector: [time, [x, y, z]] or, with a trailing number,
    /// [time, [x, y, z], a].
    struct VectorKey {
        double time;
        Vec3d vector;
        double scalar = 0.0;
    };
    /// An array of such keys, every number finite and in its range, the times strictly
    /// increasing; absent: empty. The message of a bad key names its element.
    std::vector<VectorKey> vectorKeys(std::string_view key, bool withScalar, Range vectorRange,
                                      Range scalarRange = {}) const;

    /// An array of strings; empty when the key is absent.
    std::vector<std::string> strings(std::string_view key) const;

    bool has(std::string_view key) const;
    /// Whether the key is present and holds a string (for keys that take a string or another type).
    bool holdsString(std::string_view key) const;
    /// A sub-table, or nothing when the key is absent.
    std::optional<PresetTable> table(std::string_view key) const;
    /// An array of tables (`[[key]]`); empty when the key is absent.
    std::vector<PresetTable> tableArray(std::string_view key) const;

    /// Throws InputError for the first key that no call above asked for.
    void finish() const;

    /// Throws InputError located at `key` (or at the table when the key is absent).
    [[noreturn]] void fail(std::string_view key, const std::string& message) const;

    const std::string& file() const { return mFile; }
    const std::string& path() const { return mPath; }

private:
    /// The key's node, or null; marks the key known and tells a PresetKeyLog what it is read as,
    /// with its default and range.
    const toml::node* lookup(std::string_view key, const char* type, PresetKeyFacts facts = {}) const;
    std::string readString(std::string_view key, std::string fallback, PresetKeyFacts facts) const;
    std::string keyPath(std::string_view key) const;
    std::string location(const toml::node* node) const;

    const toml::table* mTable;
    std::string mFile;
    std::string mPath;
    mutable std::vector<std::string> mKnown;
};

/// While one lives, every key a PresetTable on this thread is asked for (whether or not the
/// preset gives it) is logged with its full path and what it is read as: the keys the parsers
/// know, for checking docs/PRESETS.md against the code.
class PresetKeyLog {
public:
    struct Read {
        std::string path;      // e.g. "wind.curl_noise[0].octaves"
        std::string type;      // "number", "integer", "boolean", "string", "vec3", "table", …
        PresetKeyFacts facts;  // its default and range
    };
    PresetKeyLog();
    ~PresetKeyLog();
    PresetKeyLog(const PresetKeyLog&) = delete;
    PresetKeyLog& operator=(const PresetKeyLog&) = delete;
    const std::vector<Read>& reads() const { return mReads; }

private:
    friend class PresetTable;
    std::vector<Read> mReads;
    PresetKeyLog* mPrevious;
};

/// Parses TOML text; malformed text throws InputError "file:line:col: malformed TOML: …".
/// The returned table must outlive every PresetTable made from it.
class PresetDocument {
public:
    /// `overrides` are `--set` assignments, "key.path=value", applied in order after parsing:
    /// `scene.fps=30`, `emitter[0].rate=5000`, `wind.uniform[0].velocity=[2, 0, 0]`,
    /// `smoke.integrator=rk4` (a value that is not TOML is taken as a string). A missing table is
    /// created, and [n] one past an array's end appends a new table. The values are validated by
    /// the parsers like the file's, and errors about them name the option ("--set scene.fps=-3:
    /// scene.fps: expected a number in (0, 1000], got -3"). A malformed assignment throws
    /// InputError.
    PresetDocument(std::string_view text, std::string file, const std::vector<std::string>& overrides = {});
    ~PresetDocument();
    PresetDocument(PresetDocument&&) noexcept;
    PresetDocument& operator=(PresetDocument&&) noexcept;
    PresetTable root() const;
    const std::string& file() const { return mFile; }

private:
    void applyOverride(const std::string& assignment);

    struct Impl;
    Impl* mImpl;
    std::string mFile;
};

/// Edit distance, for "did you mean" suggestions.
std::size_t editDistance(std::string_view a, std::string_view b);

/// The closest of `candidates` to `word`, or "" when none is close enough to suggest.
std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace windfx
