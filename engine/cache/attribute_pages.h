#pragma once
// A frame's point attributes compressed with Blosc, in the layout of OpenVDB's paged streams
// (points/StreamCompression.h, PointDataLeafNode::writeBuffers): each attribute's values over
// the grid's leaves end to end, cut at leaf boundaries into pages of at most 1 MiB (a larger leaf
// is a page of its own), and every page's header (its compressed and uncompressed sizes) in the
// file before any page's body. OpenVDB's PagedOutputStream compresses each page twice on the
// writer's thread, once for its header and once for its body. Here a header is written as a
// placeholder of its final width where OpenVDB writes it; the bodies are encoded and compressed on
// every thread, a batch of pages ahead of the writer and across attributes, from the moment the
// first attribute's pages are known; the headers are filled in once the grid is written
// (FramePages::fill). Each page is one blosc chunk (LZ4, byte shuffle over the attribute's element
// size), which every OpenVDB reads as its own. Internal to the engine.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <vector>

#include "core/parallel.h"

namespace windfx {

class FramePages;

/// One attribute's pages.
class AttributePages {
public:
    /// Writes the stored bytes of leaves [first, end) end to end at `out`; called from several
    /// threads at once, for different leaves.
    using Encode = std::function<void(std::size_t first, std::size_t end, char* out)>;

    /// `leafBytes`: each leaf's stored bytes, in the order the writer visits the leaves;
    /// `elementBytes`: the size of one component of a value (the shuffle's element).
    AttributePages(const std::vector<std::size_t>& leafBytes, std::size_t elementBytes, Encode encode,
                   std::shared_ptr<FramePages> frame);
    /// Leaves the frame's pipeline, waiting for its compression in flight when that is this
    /// attribute's.
    ~AttributePages();
    AttributePages(const AttributePages&) = delete;
    AttributePages& operator=(const AttributePages&) = delete;

    /// The sizing pass: every page's header, a placeholder until the page is compressed. Joins
    /// the frame's pipeline, in the order the attributes are written.
    void writeHeaders(std::ostream& os);
    /// The data pass at leaf `leaf` (visited in order): the body of the page that begins there.
    void writeBodiesAt(std::size_t leaf, std::ostream& os);

private:
    friend class FramePages;
    struct Page {
        std::size_t firstLeaf = 0, endLeaf = 0, bytes = 0;
        bool compressed = false;  // a blosc chunk; small pages are stored as they are
        std::size_t headerWord = 0;
    };
    struct Body {
        std::unique_ptr<char[]> data;
        std::size_t capacity = 0, size = 0;
    };

    void compress(std::size_t page);

    std::vector<Page> mPages;
    std::vector<Body> mBodies;  // by page; empty once written
    std::size_t mElementBytes;
    Encode mEncode;
    std::shared_ptr<FramePages> mFrame;
    std::size_t mRun = 0;       // the run of headers in the frame's table
    std::size_t mNextPage = 0;  // the next page to write
};

/// The pages of a frame's attributes in file order: where each attribute's run of headers is in
/// the file and what belongs there, and the pipeline that compresses the bodies ahead of the
/// writer. Used by the one thread that writes the frame.
class FramePages {
public:
    FramePages() = default;
    /// Waits for the compression in flight and gives the page buffers kept for reuse back.
    ~FramePages();
    FramePages(const FramePages&) = delete;
    FramePages& operator=(const FramePages&) = delete;

    /// Writes every run of headers again where it was reserved, then goes back to the stream's end.
    void fill(std::ostream& os) const;
    /// After a failed write, on the writing thread, before the grid goes: waits for the compression
    /// in flight and starts no more (the grid's arrays may then be freed on any thread).
    void stop() noexcept;

private:
    friend class AttributePages;
    struct Item {
        AttributePages* attribute;
        std::size_t page;
    };

    std::size_t reserve(std::ostream& os, std::vector<std::int32_t> words);
    void add(AttributePages& attribute);
    void write(AttributePages& attribute, std::size_t page, std::ostream& os);
    void startAhead();
    void waitAhead();
    void forget(const AttributePages& attribute) noexcept;

    struct Run {
        std::streamoff at = 0;
        std::vector<std::int32_t> words;
    };
    std::vector<Run> mRuns;
    std::vector<Item> mItems;   // every attribute's pages, in file order
    std::size_t mNext = 0;      // the next item to write
    std::size_t mReadyEnd = 0;  // items [mNext, mReadyEnd) are compressed
    std::size_t mAheadEnd = 0;  // items [mReadyEnd, mAheadEnd) are being compressed
    TaskAhead mAhead;
};

}  // namespace windfx
