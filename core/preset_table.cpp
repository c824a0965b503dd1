#include "core/preset_table.h"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "core/errors.h"

namespace windfx {

namespace {

std::string formatNumber(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}

std::string describeNode(const toml::node& node)
{
    switch (node.type()) {
        case toml::node_type::string:
            return "a string \"" + node.as_string()->get() + "\"";
        case toml::node_type::integer:
            return "the integer " + std::to_string(node.as_integer()->get());
        case toml::node_type::floating_point:
            return "the number " + formatNumber(node.as_floating_point()->get());
        case toml::node_type::boolean:
            return node.as_boolean()->get() ? "true" : "false";
        case toml::node_type::array:
            return "an array";
        case toml::node_type::table:
            return "a table";
        default:
            return "a date or time";
    }
}

// "file:line:column", or just "file" when the position is unknown; a value given on the
// command line is located by its own text ("--set fps=30").
std::string sourceLocation(const std::string& file, const toml::source_region& src)
{
    if (src.path && src.path->rfind("--set ", 0) == 0) return *src.path;
    std::ostringstream os;
    os << file;
    if (src.begin.line > 0) os << ':' << src.begin.line << ':' << src.begin.column;
    return os.str();
}

// Where a node was given: its own source, or for a table or array that --set created (which has
// none) the source of the first value inside it.
const toml::source_region& givenAt(const toml::node& node)
{
    if (node.source().begin.line > 0 || node.source().path) return node.source();
    if (const toml::table* t = node.as_table()) {
        for (const auto& [key, child] : *t) return givenAt(child);
    } else if (const toml::array* a = node.as_array(); a && !a->empty()) {
        return givenAt(*a->get(0));
    }
    return node.source();
}

}  // namespace

bool Range::contains(double v) const
{
    if (!std::isfinite(v)) return false;
    if (minExclusive ? !(v > min) : !(v >= min)) return false;
    return v <= max;
}

std::string Range::describe() const
{
    // Built with a stream: GCC 12 warns falsely (-Wrestrict, PR 105329) on "literal" + string.
    const bool hasMin = std::isfinite(min), hasMax = std::isfinite(max);
    std::ostringstream os;
    if (hasMin && hasMax) {
        os << "a number in " << (minExclusive ? '(' : '[') << min << ", " << max << ']';
    } else if (hasMin) {
        os << "a number " << (minExclusive ? "> " : ">= ") << min;
    } else if (hasMax) {
        os << "a number <= " << max;
    } else {
        os << "a finite number";
    }
    return os.str();
}

PresetTable::PresetTable(const toml::table& table, std::string file, std::string path)
    : mTable(&table), mFile(std::move(file)), mPath(std::move(path))
{
}

std::string PresetTable::keyPath(std::string_view key) const
{
    return mPath.empty() ? std::string(key) : mPath + "." + std::string(key);
}

std::string PresetTable::location(const toml::node* node) const
{
    const toml::source_region& src = node ? node->source() : mTable->source();
    return sourceLocation(mFile, src);
}

namespace {
thread_local PresetKeyLog* gKeyLog = nullptr;

// The facts a read tells a PresetKeyLog: a numeric default and range, or a text default and choices.
PresetKeyFacts numericFacts(std::vector<double> fallback, Range range)
{
    PresetKeyFacts facts;
    facts.fallback = std::move(fallback);
    facts.range = range;
    return facts;
}

PresetKeyFacts textFacts(std::string fallback, std::vector<std::string> choices = {})
{
    PresetKeyFacts facts;
    facts.fallbackText = std::move(fallback);
    facts.choices = std::move(choices);
    return facts;
}
}  // namespace

PresetKeyLog::PresetKeyLog() : mPrevious(gKeyLog) { gKeyLog = this; }
PresetKeyLog::~PresetKeyLog() { gKeyLog = mPrevious; }

const toml::node* PresetTable::lookup(std::string_view key, const char* type, PresetKeyFacts facts) const
{
    if (std::find(mKnown.begin(), mKnown.end(), key) == mKnown.end()) mKnown.emplace_back(key);
    if (gKeyLog) gKeyLog->mReads.push_back({keyPath(key), type, std::move(facts)});
    return mTable->get(key);
}

bool PresetTable::has(std::string_view key) const { return mTable->get(key) != nullptr; }

bool PresetTable::holdsString(std::string_view key) const
{
    const toml::node* node = mTable->get(key);
    return node && node->is_string();
}

std::vector<std::string> PresetTable::strings(std::string_view key) const
{
    const toml::node* node = lookup(key, "array of strings");
    if (!node) return {};
    auto* a = node->as_array();
    if (!a) fail(key, "expected an array of strings, got " + describeNode(*node));
    std::vector<std::string> values;
    for (std::size_t i = 0; i < a->size(); ++i) {
        auto* s = a->get(i)->as_string();
        if (!s)
            fail(key, "expected an array of strings, element " + std::to_string(i) + " is " + describeNode(*a->get(i)));
        values.push_back(s->get());
    }
    return values;
}

void PresetTable::fail(std::string_view key, const std::string& message) const
{
    throw InputError(location(mTable->get(key)) + ": " + keyPath(key) + ": " + message);
}

double PresetTable::number(std::string_view key, double fallback, Range range) const
{
    const toml::node* node = lookup(key, "number", numericFacts({fallback}, range));
    if (!node) return fallback;
    double v;
    if (auto* i = node->as_integer()) {
        v = static_cast<double>(i->get());
    } else if (auto* f = node->as_floating_point()) {
        v = f->get();
    } else {
        fail(key, "expected a number, got " + describeNode(*node));
    }
    if (!range.contains(v)) {
        fail(key, "expected " + range.describe() + ", got " + formatNumber(v));
    }
    return v;
}

std::int64_t PresetTable::integer(std::string_view key, std::int64_t fallback, std::int64_t min, std::int64_t max) const
{
    const toml::node* node =
        lookup(key, "integer", numericFacts({double(fallback)}, Range::between(double(min), double(max))));
    if (!node) return fallback;
    auto* i = node->as_integer();
    if (!i) fail(key, "expected an integer, got " + describeNode(*node));
    const std::int64_t v = i->get();
    if (v < min || v > max) {
        fail(key, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                      std::to_string(v));
    }
    return v;
}

bool PresetTable::boolean(std::string_view key, bool fallback) const
{
    const toml::node* node = lookup(key, "boolean", textFacts(fallback ? "true" : "false"));
    if (!node) return fallback;
    auto* b = node->as_boolean();
    if (!b) fail(key, "expected true or false, got " + describeNode(*node));
    return b->get();
}

std::string PresetTable::string(std::string_view key, std::string fallback) const
{
    return readString(key, fallback, textFacts(fallback));
}

std::string PresetTable::readString(std::string_view key, std::string fallback, PresetKeyFacts facts) const
{
    const toml::node* node = lookup(key, "string", std::move(facts));
    if (!node) return fallback;
    auto* s = node->as_string();
    if (!s) fail(key, "expected a string, got " + describeNode(*node));
    return s->get();
}

std::string PresetTable::choice(std::string_view key, std::string fallback,
                                const std::vector<std::string>& choices) const
{
    std::string v = readString(key, fallback, textFacts(fallback, choices));
    if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
    std::string hint = closestMatch(v, choices);
    fail(key,
         "expected one of " + list + ", got \"" + v + "\"" + (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
}

Vec3d PresetTable::vec3(std::string_view key, Vec3d fallback, Range range) const
{
    const toml::node* node = lookup(key, "vec3", numericFacts({fallback[0], fallback[1], fallback[2]}, range));
    if (!node) return fallback;
    auto* a = node->as_array();
    if (!a || a->size() != 3) fail(key, "expected an array of three numbers, got " + describeNode(*node));
    Vec3d v;
    for (int i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(static_cast<std::size_t>(i));
        double c;
        if (auto* n = e.as_integer()) {
            c = static_cast<double>(n->get());
        } else if (auto* f = e.as_floating_point()) {
            c = f->get();
        } else {
            fail(key, "expected an array of three numbers, element " + std::to_string(i) + " is " + describeNode(e));
        }
        if (!range.contains(c)) {
            fail(key, "element " + std::to_string(i) + ": expected " + range.describe() + ", got " + formatNumber(c));
        }
        v[i] = c;
    }
    return v;
}

std::vector<std::pair<double, double>> PresetTable::numberPairs(std::string_view key, Range first, Range second) const
{
    const toml::node* node = lookup(key, "array of pairs");
    if (!node) return {};
    auto* a = node->as_array();
    const std::string expected = "expected an array of [number, number] pairs";
    if (!a) fail(key, expected + ", got " + describeNode(*node));
    std::vector<std::pair<double, double>> pairs;
    for (std::size_t i = 0; i < a->size(); ++i) {
        auto* pair = a->get(i)->as_array();
        if (!pair || pair->size() != 2) {
            fail(key, expected + ", element " + std::to_string(i) + " is " + describeNode(*a->get(i)));
        }
        double v[2];
        for (std::size_t j = 0; j < 2; ++j) {
            const toml::node& e = *pair->get(j);
            if (auto* n = e.as_integer()) {
                v[j] = static_cast<double>(n->get());
            } else if (auto* f = e.as_floating_point()) {
                v[j] = f->get();
            } else {
                fail(key, expected + ", element " + std::to_string(i) + " holds " + describeNode(e));
            }
            const Range& range = j == 0 ? first : second;
            if (!range.contains(v[j])) {
                fail(key, "element " + std::to_string(i) + "[" + std::to_string(j) + "]: expected " + range.describe() +
                              ", got " + formatNumber(v[j]));
            }
        }
        pairs.emplace_back(v[0], v[1]);
    }
    return pairs;
}

std::vector<PresetTable::VectorKey> PresetTable::vectorKeys(std::string_view key, bool withScalar, Range vectorRange,
                                                            Range scalarRange) const
{
    const toml::node* node =
        lookup(key, withScalar ? "array of [time, vec3, number] keys" : "array of [time, vec3] keys");
    if (!node) return {};
    const std::string shape = withScalar ? "[time, [x, y, z], number]" : "[time, [x, y, z]]";
    auto* a = node->as_array();
    if (!a) fail(key, "expected an array of " + shape + " keys, got " + describeNode(*node));
    if (a->empty()) fail(key, "expected at least one " + shape + " key, got an empty array");
    auto numberOf = [&](const toml::node& e, std::size_t i, const std::string& what, Range range) {
        double v;
        if (auto* n = e.as_integer()) {
            v = static_cast<double>(n->get());
        } else if (auto* f = e.as_floating_point()) {
            v = f->get();
        } else {
            fail(key, "element " + std::to_string(i) + ": " + what + " must be a number, got " + describeNode(e));
        }
        if (!std::isfinite(v) || !range.contains(v)) {
            fail(key, "element " + std::to_string(i) + ": " + what + " expected " +
                          (std::isfinite(v) ? range.describe() : std::string("a finite number")) + ", got " +
                          formatNumber(v));
        }
        return v;
    };
    std::vector<VectorKey> keys;
    for (std::size_t i = 0; i < a->size(); ++i) {
        auto* k = a->get(i)->as_array();
        const std::size_t size = withScalar ? 3 : 2;
        if (!k || k->size() != size || !k->get(1)->is_array() || k->get(1)->as_array()->size() != 3) {
            fail(key, "element " + std::to_string(i) + ": expected " + shape + ", got " + describeNode(*a->get(i)));
        }
        VectorKey v;
        v.time = numberOf(*k->get(0), i, "the time", Range::between(-1e9, 1e9));
        const toml::array& xyz = *k->get(1)->as_array();
        for (int c = 0; c < 3; ++c)
            v.vector[c] =
                numberOf(*xyz.get(static_cast<std::size_t>(c)), i, std::string("component ") + "xyz"[c], vectorRange);
        if (withScalar) v.scalar = numberOf(*k->get(2), i, "the number", scalarRange);
        if (!keys.empty() && !(v.time > keys.back().time)) {
            fail(key, "element " + std::to_string(i) + ": time " + formatNumber(v.time) + " is not after element " +
                          std::to_string(i - 1) + "'s time " + formatNumber(keys.back().time) +
                          " (keys must be in time order)");
        }
        keys.push_back(v);
    }
    return keys;
}

std::pair<std::int64_t, std::int64_t> PresetTable::integerPair(std::string_view key,
                                                               std::pair<std::int64_t, std::int64_t> fallback,
                                                               std::int64_t min, std::int64_t max) const
{
    const toml::node* node = lookup(
        key, "[integer, integer]",
        numericFacts({double(fallback.first), double(fallback.second)}, Range::between(double(min), double(max))));
    if (!node) return fallback;
    auto* a = node->as_array();
    if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer()) {
        fail(key, "expected an array of two integers [first, last], got " + describeNode(*node));
    }
    const std::int64_t lo = a->get(0)->as_integer()->get(), hi = a->get(1)->as_integer()->get();
    if (lo < min || hi > max || lo > hi) {
        fail(key, "expected [first, last] with " + std::to_string(min) + " <= first <= last <= " + std::to_string(max) +
                      ", got [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return {lo, hi};
}

std::optional<PresetTable> PresetTable::table(std::string_view key) const
{
    const toml::node* node = lookup(key, "table");
    if (!node) return std::nullopt;
    auto* t = node->as_table();
    if (!t) fail(key, "expected a table, got " + describeNode(*node));
    return PresetTable(*t, mFile, keyPath(key));
}

std::vector<PresetTable> PresetTable::tableArray(std::string_view key) const
{
    const toml::node* node = lookup(key, "array of tables");
    if (!node) return {};
    auto* a = node->as_array();
    if (!a || !a->is_array_of_tables()) {
        fail(key, "expected an array of tables ([[" + keyPath(key) + "]]), got " + describeNode(*node));
    }
    std::vector<PresetTable> tables;
    for (std::size_t i = 0; i < a->size(); ++i) {
        tables.emplace_back(*a->get(i)->as_table(), mFile, keyPath(key) + "[" + std::to_string(i) + "]");
    }
    return tables;
}

void PresetTable::finish() const
{
    for (const auto& [key, node] : *mTable) {
        const std::string_view name = key.str();
        if (std::find(mKnown.begin(), mKnown.end(), name) != mKnown.end()) continue;
        const std::string hint = closestMatch(name, mKnown);
        // A key given by --set has no place in the file; its value knows the option.
        const toml::source_region& where = key.source().begin.line > 0 ? key.source() : givenAt(node);
        throw InputError(sourceLocation(mFile, where) + ": " + keyPath(name) + ": unknown key" +
                         (hint.empty() ? "" : " (did you mean \"" + keyPath(hint) + "\"?)"));
    }
}

struct PresetDocument::Impl {
    toml::table table;
};

namespace {

// One `--set` path segment: a bare key, and an array index when it names an element ("emitter[1]").
struct PathStep {
    std::string key;
    std::optional<std::size_t> index;
};

std::vector<PathStep> parseOverridePath(const std::string& path, const std::string& what)
{
    std::vector<PathStep> steps;
    std::size_t at = 0;
    while (at <= path.size()) {
        const std::size_t dot = std::min(path.find('.', at), path.size());
        std::string segment = path.substr(at, dot - at);
        PathStep step;
        if (const std::size_t open = segment.find('['); open != std::string::npos) {
            const std::string digits = segment.substr(open + 1, segment.size() - open - 2);
            if (segment.back() != ']' || digits.empty() ||
                digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) {
                throw InputError(what + ": expected key.path=value, with [n] after an array's name, got \"" + path +
                                 "\"");
            }
            step.index = static_cast<std::size_t>(std::stoul(digits));
            segment.resize(open);
        }
        if (segment.empty() ||
            segment.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") !=
                std::string::npos) {
            throw InputError(what + ": expected key.path=value with keys of A-Z a-z 0-9 _ -, got \"" + path + "\"");
        }
        step.key = segment;
        steps.push_back(std::move(step));
        at = dot + 1;
    }
    return steps;
}

// The value of `--set key=value` as TOML (a number, a boolean, an array, a quoted string, an inline
// table) or, when it is not valid TOML, as the string it spells (`--set smoke.integrator=rk4`).
// Its source is the option's own text, so errors about it name the option.
toml::table parseOverrideValue(const std::string& value, const std::string& what)
{
    try {
        return toml::parse("value = " + value, what);
    } catch (const toml::parse_error&) {
    }
    std::string quoted = "\"";
    for (char c : value) {
        if (c == '"' || c == '\\') quoted += '\\';
        if (static_cast<unsigned char>(c) < 0x20) throw InputError(what + ": the value holds a control character");
        quoted += c;
    }
    return toml::parse("value = " + quoted + "\"", what);
}

}  // namespace

PresetDocument::PresetDocument(std::string_view text, std::string file, const std::vector<std::string>& overrides)
    : mImpl(new Impl), mFile(std::move(file))
{
    try {
        mImpl->table = toml::parse(text, mFile);
    } catch (const toml::parse_error& e) {
        const auto& src = e.source();
        delete mImpl;
        mImpl = nullptr;
        throw InputError(sourceLocation(mFile, src) + ": malformed TOML: " + std::string(e.description()));
    }
    try {
        for (const std::string& o : overrides) applyOverride(o);
    } catch (...) {
        delete mImpl;
        mImpl = nullptr;
        throw;
    }
}

void PresetDocument::applyOverride(const std::string& assignment)
{
    const std::string what = "--set " + assignment;
    const std::size_t equals = assignment.find('=');
    if (equals == std::string::npos) throw InputError(what + ": expected key.path=value");
    const std::vector<PathStep> steps = parseOverridePath(assignment.substr(0, equals), what);
    toml::table value = parseOverrideValue(assignment.substr(equals + 1), what);
    toml::table* table = &mImpl->table;
    std::string walked;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const PathStep& step = steps[i];
        const bool last = i + 1 == steps.size();
        walked += (walked.empty() ? "" : ".") + step.key;
        if (step.index) {
            toml::array* array = (*table)[step.key].as_array();
            if (!array && !table->contains(step.key)) {
                table->insert(step.key, toml::array{});
                array = (*table)[step.key].as_array();
            }
            const std::size_t size = array ? array->size() : 0;
            if (!array || (size > 0 && !array->is_array_of_tables())) {
                throw InputError(what + ": " + walked + " is not an array of tables");
            }
            if (*step.index > size) {
                throw InputError(what + ": " + walked + " has " + std::to_string(size) +
                                 (size == 1 ? " entry" : " entries") + ": give an index up to [" +
                                 std::to_string(size) + "] (which adds one)");
            }
            if (*step.index == size) array->push_back(toml::table{});
            // Appended piece by piece: GCC 12 warns falsely (-Wrestrict, PR 105329) on "[" + string.
            walked.append(1, '[').append(std::to_string(*step.index)).append(1, ']');
            if (last) throw InputError(what + ": " + walked + " is a table: set one of its keys");
            table = array->get(*step.index)->as_table();
            continue;
        }
        if (last) {
            table->insert_or_assign(step.key, std::move(*value.get("value")));
            break;
        }
        if (!table->contains(step.key)) table->insert(step.key, toml::table{});
        if (const toml::array* array = (*table)[step.key].as_array(); array && array->is_array_of_tables()) {
            throw InputError(what + ": " + walked + " is an array of tables: name an entry, e.g. " + walked + "[0]");
        }
        table = (*table)[step.key].as_table();
        if (!table) throw InputError(what + ": " + walked + " is not a table");
    }
}

PresetDocument::~PresetDocument() { delete mImpl; }
PresetDocument::PresetDocument(PresetDocument&& o) noexcept : mImpl(o.mImpl), mFile(std::move(o.mFile))
{
    o.mImpl = nullptr;
}
PresetDocument& PresetDocument::operator=(PresetDocument&& o) noexcept
{
    std::swap(mImpl, o.mImpl);
    std::swap(mFile, o.mFile);
    return *this;
}

PresetTable PresetDocument::root() const { return PresetTable(mImpl->table, mFile, ""); }

std::size_t editDistance(std::string_view a, std::string_view b)
{
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates)
{
    std::string best;
    std::size_t bestDistance = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const auto& c : candidates) {
        const std::size_t d = editDistance(word, c);
        if (d < bestDistance) {
            bestDistance = d;
            best = c;
        }
    }
    return best;
}

}  // namespace windfx
