#pragma once
// An OpenVDB point attribute array that holds no values: it encodes its leaf's points from the
// frame's columns when the file writer asks for them, so a frame is written without its point
// grid ever being whole in memory (streamed_point_grid.cpp). To OpenVDB it is the
// TypedAttributeArray<Value, Codec> it stands for: the same type name, flags, metadata, bytes and
// memUsage, and so the same file. It can only be written; anything else throws. Internal to the
// engine (it exposes OpenVDB types).
#include <openvdb/io/io.h>
#include <openvdb/math/Math.h>
#include <openvdb/points/AttributeArray.h>
#include <openvdb/points/StreamCompression.h>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <vector>

#include "core/parallel.h"
#include "engine/cache/attribute_pages.h"

namespace windfx {

/// The size of one component of a stored value: what Blosc's shuffle groups the bytes by (the
/// 2-byte levels of a fixed-point Vec3, the 8 bytes of an id).
template <class Storage>
constexpr std::size_t storedElementBytes()
{
    if constexpr (requires { typename Storage::ValueType; })
        return sizeof(typename Storage::ValueType);
    else
        return sizeof(Storage);
}

/// One attribute of a frame, shared by the arrays of every leaf: it encodes points given by
/// their frame index, hands the writer one leaf's values at a time and hears when every leaf's
/// values have gone into the file. The writer asks for the leaves in the tree's order. Written
/// with Blosc, the column's pages (attribute_pages.h) are encoded and compressed on every thread
/// ahead of the writer; written without, the column encodes the leaves ahead in batches, in
/// parallel.
template <class Storage>
struct StreamedColumn {
    struct Leaf {
        const std::uint32_t* order = nullptr;  // the leaf's points are the frame's order[0, size)
        std::uint32_t size = 0;
        bool uniform = false;  // stored as one value: nothing to encode ahead
        Storage uniformValue{};
    };
    /// Writes the stored values of the frame's points order[0, count) to out[0, count); called
    /// from several threads at once.
    std::function<void(const std::uint32_t* order, std::size_t count, Storage* out)> encode;
    /// Called once, after the last leaf's values were written (not merely sized).
    std::function<void()> written;
    std::vector<Leaf> leaves;  // in the order the writer visits them
    std::size_t leavesLeft = 0;
    std::shared_ptr<FramePages> pageHeaders;  // the frame's, filled in once the grid is written

    /// The column's pages, made on the first call (every leaf's uniformity is settled by then).
    AttributePages& pages()
    {
        if (!mPages) {
            std::vector<std::size_t> bytes(leaves.size());
            for (std::size_t s = 0; s < leaves.size(); ++s)
                bytes[s] = (leaves[s].uniform ? 1 : std::size_t(leaves[s].size)) * sizeof(Storage);
            mPages = std::make_unique<AttributePages>(
                bytes, storedElementBytes<Storage>(),
                [this](std::size_t first, std::size_t end, char* out) {
                    auto* values = reinterpret_cast<Storage*>(out);
                    for (std::size_t s = first; s < end; ++s) {
                        const Leaf& leaf = leaves[s];
                        if (leaf.uniform) {
                            *values++ = leaf.uniformValue;
                        } else {
                            encode(leaf.order, leaf.size, values);
                            values += leaf.size;
                        }
                    }
                },
                pageHeaders);
        }
        return *mPages;
    }

    /// The values of leaf `sequence`, valid until the next call.
    const Storage* values(std::size_t sequence)
    {
        if (sequence < mBatchBegin || sequence >= mBatchEnd) encodeBatchFrom(sequence);
        return mBatch.data() + mOffsets[sequence - mBatchBegin];
    }

    void leafWritten()
    {
        if (leavesLeft > 0 && --leavesLeft == 0) {
            mBatch = {}, mOffsets = {}, mBatchBegin = mBatchEnd = 0;
            mPages.reset();
            if (written) written();
        }
    }

private:
    static constexpr std::size_t kBatchPoints = 1 << 15;

    void encodeBatchFrom(std::size_t first)
    {
        mOffsets.clear();
        std::size_t points = 0, end = first;
        for (; end < leaves.size() && (end == first || points < kBatchPoints); ++end) {
            mOffsets.push_back(points);
            points += leaves[end].uniform ? 0 : leaves[end].size;
        }
        mBatch.resize(points);
        forEachIndex(first, end, [&](std::size_t s) {
            if (!leaves[s].uniform) encode(leaves[s].order, leaves[s].size, mBatch.data() + mOffsets[s - first]);
        });
        mBatchBegin = first, mBatchEnd = end;
    }

    std::vector<Storage> mBatch;
    std::vector<std::size_t> mOffsets;
    std::size_t mBatchBegin = 0, mBatchEnd = 0;
    std::unique_ptr<AttributePages> mPages;
};

template <class Value, class Codec>
class StreamedAttributeArray final : public openvdb::points::AttributeArray {
public:
    using Typed = openvdb::points::TypedAttributeArray<Value, Codec>;
    using Storage = typename Typed::StorageType;
    using Column = StreamedColumn<Storage>;
    using Index = openvdb::Index;

    /// The array of the column's leaf `sequence`.
    StreamedAttributeArray(std::shared_ptr<Column> column, std::size_t sequence)
        : mColumn(std::move(column)), mSequence(sequence), mSize(mColumn->leaves.at(sequence).size)
    {
        setConstantStride(true);  // what a TypedAttributeArray of stride 1 carries in its flags
        mIsUniform = false;
    }

    /// Encodes the leaf's values and, when they all decode to one value, stores that value the way
    /// TypedAttributeArray::compact() would: OpenVDB's converters compact every array they fill.
    /// Safe to call for different arrays at once; `scratch` is the caller's.
    void compactLikeTyped(std::vector<Storage>& scratch)
    {
        // Sized as it is needed: most leaves settle after two values.
        if (scratch.size() < std::min<std::size_t>(mSize, 2)) scratch.resize(2);
        Value first, value;
        const std::uint32_t* order = mColumn->leaves[mSequence].order;
        auto allFirst = [&](Index begin, Index end) {
            mColumn->encode(order + begin, end - begin, scratch.data() + begin);
            for (Index i = begin; i < end; ++i) {
                Codec::decode(scratch[i], value);
                if (!openvdb::math::isExactlyEqual(value, first)) return false;
            }
            return true;
        };
        // Most arrays differ in their first two values: the rest is encoded only when they agree.
        mColumn->encode(order, 1, scratch.data());
        Codec::decode(scratch[0], first);
        const Index head = std::min<Index>(mSize, 2);
        if (!allFirst(1, head)) return;
        if (scratch.size() < mSize) scratch.resize(mSize);
        if (!allFirst(head, mSize)) return;
        Codec::encode(first, mUniformValue);
        mIsUniform = true;
        mColumn->leaves[mSequence].uniform = true;
        mColumn->leaves[mSequence].uniformValue = mUniformValue;
    }

    const openvdb::NamePair& type() const override { return Typed::attributeType(); }
    Index size() const override { return mSize; }
    Index stride() const override { return 1; }
    Index dataSize() const override { return mSize; }
    openvdb::Name valueType() const override { return openvdb::typeNameAsString<Value>(); }
    openvdb::Name codecType() const override { return Codec::name(); }
    Index valueTypeSize() const override { return sizeof(Value); }
    Index storageTypeSize() const override { return sizeof(Storage); }
    bool valueTypeIsFloatingPoint() const override { return prototype().valueTypeIsFloatingPoint(); }
    bool valueTypeIsClass() const override { return prototype().valueTypeIsClass(); }
    bool valueTypeIsVector() const override { return prototype().valueTypeIsVector(); }
    bool valueTypeIsQuaternion() const override { return prototype().valueTypeIsQuaternion(); }
    bool valueTypeIsMatrix() const override { return prototype().valueTypeIsMatrix(); }
    // What the typed array would hold, so the file's file_mem_bytes is what a reader will load.
    size_t memUsage() const override { return sizeof(Typed) + storedBytes(); }
    size_t memUsageIfLoaded() const override { return memUsage(); }
    bool isUniform() const override { return mIsUniform; }
    bool compact() override { return mIsUniform; }

    void writeMetadata(std::ostream& os, bool outputTransient, bool paged) const override
    {
        if (!outputTransient && isTransient()) return;
        const bool blosc = openvdb::io::getDataCompression(os) & openvdb::io::COMPRESS_BLOSC;
        std::uint8_t serialization = 0;
        std::size_t compressedBytes = 0;
        if (mIsUniform) {
            serialization |= WRITEUNIFORM;
            if (blosc && paged) serialization |= WRITEPAGED;
        } else if (blosc) {
            if (paged) {
                serialization |= WRITEPAGED;
            } else {
                const Storage* values = encoded();
                compressedBytes =
                    openvdb::compression::bloscCompressedSize(reinterpret_cast<const char*>(values), storedBytes());
            }
        }
        const openvdb::Index64 bytes =
            sizeof(openvdb::Int16) + sizeof(Index) + (compressedBytes > 0 ? compressedBytes : storedBytes());
        const std::uint8_t flags = mFlags;
        const Index size = mSize;
        os.write(reinterpret_cast<const char*>(&bytes), sizeof(bytes));
        os.write(reinterpret_cast<const char*>(&flags), sizeof(flags));
        os.write(reinterpret_cast<const char*>(&serialization), sizeof(serialization));
        os.write(reinterpret_cast<const char*>(&size), sizeof(size));
    }

    void writeBuffers(std::ostream& os, bool outputTransient) const override
    {
        if (!outputTransient && isTransient()) return;
        const char* values = reinterpret_cast<const char*>(mIsUniform ? &mUniformValue : encoded());
        if (mIsUniform) {
            os.write(values, sizeof(Storage));
            return;
        }
        std::uint8_t compressed = 0;
        if (openvdb::io::getDataCompression(os) & openvdb::io::COMPRESS_BLOSC) {
            std::size_t bytes = 0;
            const std::unique_ptr<char[]> buffer = openvdb::compression::bloscCompress(values, storedBytes(), bytes);
            if (buffer) {
                compressed = 1;
                os.write(reinterpret_cast<const char*>(&compressed), sizeof(compressed));
                os.write(buffer.get(), static_cast<std::streamsize>(bytes));
                return;
            }
        }
        os.write(reinterpret_cast<const char*>(&compressed), sizeof(compressed));
        os.write(values, static_cast<std::streamsize>(storedBytes()));
    }

    void writePagedBuffers(openvdb::compression::PagedOutputStream& os, bool outputTransient) const override
    {
        if (!outputTransient && isTransient()) return;
        const bool sizing = os.sizeOnly();
        std::ostream& out = os.getOutputStream();
        if (!(openvdb::io::getDataCompression(out) & openvdb::io::COMPRESS_BLOSC)) {
            if (!sizing) writeBuffers(out, outputTransient);
        } else if (sizing) {
            // Past OpenVDB's own paged stream, which is left empty: its flush writes nothing.
            if (mSequence == 0) mColumn->pages().writeHeaders(out);
        } else {
            mColumn->pages().writeBodiesAt(mSequence, out);
        }
        if (!sizing) mColumn->leafWritten();
    }

    void write(std::ostream& os, bool outputTransient) const override
    {
        writeMetadata(os, outputTransient, /*paged=*/false);
        writeBuffers(os, outputTransient);
    }
    void write(std::ostream& os) const override { write(os, /*outputTransient=*/false); }
    void loadData() const override {}
    bool isDataLoaded() const override { return true; }

    // Reading, copying and changing values are not what this array is for.
    openvdb::points::AttributeArray::Ptr copy() const override { unsupported(); }
    void expand(bool) override { unsupported(); }
    void collapse() override { unsupported(); }
    void read(std::istream&) override { unsupported(); }
    void readMetadata(std::istream&) override { unsupported(); }
    void readBuffers(std::istream&) override { unsupported(); }
    void readPagedBuffers(openvdb::compression::PagedInputStream&) override { unsupported(); }

private:
    [[noreturn]] static void unsupported()
    {
        OPENVDB_THROW(openvdb::NotImplementedError, "a streamed point attribute can only be written to a file");
    }
    static const Typed& prototype()
    {
        static const Typed typed;
        return typed;
    }
    std::size_t storedBytes() const { return (mIsUniform ? 1 : std::size_t(mSize)) * sizeof(Storage); }
    const Storage* encoded() const { return mColumn->values(mSequence); }

    bool isEqual(const openvdb::points::AttributeArray&) const override { unsupported(); }
    char* dataAsByteArray() override { unsupported(); }
    const char* dataAsByteArray() const override { unsupported(); }
    AccessorBasePtr getAccessor() const override { unsupported(); }

    std::shared_ptr<Column> mColumn;
    std::size_t mSequence;
    Index mSize;
    Storage mUniformValue{};
};

}  // namespace windfx
