#pragma once
// One attribute of a frame file compressed with Blosc, in the layout of OpenVDB's paged streams
// (points/StreamCompression.h, PointDataLeafNode::writeBuffers): the values of the grid's leaves
// end to end, cut at leaf boundaries into pages of at most 1 MiB (a larger leaf is a page of its
// own), and every page's header (its compressed and uncompressed sizes) in the file before any
// page's body. OpenVDB's PagedOutputStream compresses each page twice on the writer's thread,
// once for the header and once for the body. Here a header is written as a placeholder of its
// final width where OpenVDB writes it; the bodies are encoded and compressed on every thread,
// a batch of pages ahead of the writer; the headers are filled in once the grid is written
// (PageHeaders::fill). Each page is one blosc chunk (LZ4, byte shuffle over the attribute's
// element size), so any OpenVDB reads the file as its own. Internal to the engine.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <vector>

namespace windfx {

/// The page headers of a frame's attributes: where each attribute's run of headers is in the
/// file, and what belongs there. Used by one writing thread.
class PageHeaders {
public:
    /// Writes `words` at the stream's position and remembers where; returns the run's number.
    std::size_t reserve(std::ostream& os, std::vector<std::int32_t> words);
    std::int32_t& word(std::size_t run, std::size_t index) { return mRuns[run].words[index]; }
    /// Writes every run again where it was reserved, then goes back to the stream's end.
    void fill(std::ostream& os) const;

private:
    struct Run {
        std::streamoff at = 0;
        std::vector<std::int32_t> words;
    };
    std::vector<Run> mRuns;
};

class AttributePages {
public:
    /// Writes the stored bytes of leaves [first, end) end to end at `out`; called from several
    /// threads at once, for different leaves.
    using Encode = std::function<void(std::size_t first, std::size_t end, char* out)>;

    /// `leafBytes`: each leaf's stored bytes, in the order the writer visits the leaves;
    /// `elementBytes`: the size of one component of a value (the shuffle's element).
    AttributePages(const std::vector<std::size_t>& leafBytes, std::size_t elementBytes, Encode encode,
                   std::shared_ptr<PageHeaders> headers);
    ~AttributePages();
    AttributePages(const AttributePages&) = delete;
    AttributePages& operator=(const AttributePages&) = delete;

    /// The sizing pass: every page's header, a placeholder until the page is compressed.
    void writeHeaders(std::ostream& os);
    /// The data pass at leaf `leaf` (visited in order): the body of the page that begins there.
    void writeBodiesAt(std::size_t leaf, std::ostream& os);

    std::size_t pageCount() const { return mPages.size(); }

private:
    struct Page {
        std::size_t firstLeaf = 0, endLeaf = 0, bytes = 0;
        bool compressed = false;  // a blosc chunk; small pages are stored as they are
        std::size_t headerWord = 0;
    };
    struct Body {
        std::unique_ptr<char[]> data;
        std::size_t capacity = 0, size = 0;
    };

    void compress(std::size_t first, std::size_t end);
    void startAhead();
    void waitAhead();

    std::vector<Page> mPages;
    std::size_t mElementBytes;
    Encode mEncode;
    std::shared_ptr<PageHeaders> mHeaders;
    std::size_t mRun = 0;
    std::vector<Body> mBodies;              // by page; empty once written
    std::vector<std::vector<char>> mSpare;  // buffers of written pages, for the next batch
    std::size_t mNextPage = 0;              // the next page to write
    std::size_t mReadyEnd = 0;              // pages [mNextPage, mReadyEnd) are compressed
    std::size_t mAheadEnd = 0;              // pages [mReadyEnd, mAheadEnd) are being compressed
    struct Ahead;
    std::unique_ptr<Ahead> mAhead;
};

}  // namespace windfx
