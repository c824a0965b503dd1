#include "core/preset_table.h"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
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

// "file:line:column", or just "file" when the position is unknown.
std::string sourceLocation(const std::string& file, const toml::source_region& src)
{
    std::ostringstream os;
    os << file;
    if (src.begin.line > 0) os << ':' << src.begin.line << ':' << src.begin.column;
    return os.str();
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
}  // namespace

PresetKeyLog::PresetKeyLog() : mPrevious(gKeyLog) { gKeyLog = this; }
PresetKeyLog::~PresetKeyLog() { gKeyLog = mPrevious; }

const toml::node* PresetTable::lookup(std::string_view key, const char* type) const
{
    if (std::find(mKnown.begin(), mKnown.end(), key) == mKnown.end()) mKnown.emplace_back(key);
    if (gKeyLog) gKeyLog->mReads.push_back({keyPath(key), type});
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
    const toml::node* node = lookup(key, "number");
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
    const toml::node* node = lookup(key, "integer");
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
    const toml::node* node = lookup(key, "boolean");
    if (!node) return fallback;
    auto* b = node->as_boolean();
    if (!b) fail(key, "expected true or false, got " + describeNode(*node));
    return b->get();
}

std::string PresetTable::string(std::string_view key, std::string fallback) const
{
    const toml::node* node = lookup(key, "string");
    if (!node) return fallback;
    auto* s = node->as_string();
    if (!s) fail(key, "expected a string, got " + describeNode(*node));
    return s->get();
}

std::string PresetTable::choice(std::string_view key, std::string fallback,
                                const std::vector<std::string>& choices) const
{
    std::string v = string(key, std::move(fallback));
    if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
    std::string hint = closestMatch(v, choices);
    fail(key,
         "expected one of " + list + ", got \"" + v + "\"" + (hint.empty() ? "" : " (did you mean \"" + hint + "\"?)"));
}

Vec3d PresetTable::vec3(std::string_view key, Vec3d fallback, Range range) const
{
    const toml::node* node = lookup(key, "vec3");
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

std::pair<std::int64_t, std::int64_t> PresetTable::integerPair(std::string_view key,
                                                               std::pair<std::int64_t, std::int64_t> fallback,
                                                               std::int64_t min, std::int64_t max) const
{
    const toml::node* node = lookup(key, "[integer, integer]");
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
        throw InputError(sourceLocation(mFile, key.source()) + ": " + keyPath(name) + ": unknown key" +
                         (hint.empty() ? "" : " (did you mean \"" + keyPath(hint) + "\"?)"));
    }
}

struct PresetDocument::Impl {
    toml::table table;
};

PresetDocument::PresetDocument(std::string_view text, std::string file) : mImpl(new Impl), mFile(std::move(file))
{
    try {
        mImpl->table = toml::parse(text, mFile);
    } catch (const toml::parse_error& e) {
        const auto& src = e.source();
        delete mImpl;
        mImpl = nullptr;
        throw InputError(sourceLocation(mFile, src) + ": malformed TOML: " + std::string(e.description()));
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
