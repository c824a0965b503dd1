#include "engine/cache/attribute_pages.h"

#include <blosc.h>

#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "core/errors.h"

namespace windfx {

namespace {

// points/StreamCompression.h: PageSize. OpenVDB's reader takes any cut at leaf boundaries; this
// one keeps OpenVDB's, which vdb_file_check.cpp also holds a file to.
constexpr std::size_t kPageBytes = 1 << 20;
// Below this OpenVDB pads a page with zeros before compressing it; such a page is stored as it is.
constexpr std::size_t kSmallestCompressed = 128;
// Pages compressed ahead of the writer per batch: a few for every thread, ~8 MiB held.
constexpr std::size_t kBatchPages = 8;
// OpenVDB's own choice (bloscCompress): LZ4 at its best ratio, one block per page.
constexpr int kCompressionLevel = 9;

// Page buffers the writing thread passes from written pages to the next batch and from attribute
// to attribute, so compressing seldom waits on fresh memory's page faults. At most two batches of
// page-sized buffers are kept (~16 MiB), and given back when the frame is written.
struct SpareBuffer {
    std::unique_ptr<char[]> data;
    std::size_t capacity = 0;
};
thread_local std::vector<SpareBuffer> tSpare;
constexpr std::size_t kSpareBytes = kPageBytes + BLOSC_MAX_OVERHEAD;

}  // namespace

AttributePages::AttributePages(const std::vector<std::size_t>& leafBytes, std::size_t elementBytes, Encode encode,
                               std::shared_ptr<FramePages> frame)
    : mElementBytes(std::clamp<std::size_t>(elementBytes, 1, 255)), mEncode(std::move(encode)), mFrame(std::move(frame))
{
    // PagedOutputStream's cut: a leaf that does not fit the page closes it; a leaf larger than a
    // page is a page of its own.
    Page page;
    auto close = [&](std::size_t end) {
        if (page.bytes == 0) return;
        page.endLeaf = end;
        page.compressed = page.bytes >= kSmallestCompressed;
        if (page.bytes > std::size_t(std::numeric_limits<std::int32_t>::max()) - BLOSC_MAX_OVERHEAD)
            throw RuntimeError("a point leaf of " + std::to_string(page.bytes) + " bytes is too large to write");
        mPages.push_back(page);
        page = Page{end, end, 0, false, 0};
    };
    for (std::size_t l = 0; l < leafBytes.size(); ++l) {
        if (page.bytes > 0 && page.bytes + leafBytes[l] > kPageBytes) close(l);
        page.bytes += leafBytes[l];
        if (page.bytes > kPageBytes) close(l + 1);
    }
    close(leafBytes.size());
    mBodies.resize(mPages.size());
}

AttributePages::~AttributePages() { mFrame->forget(*this); }

void AttributePages::writeHeaders(std::ostream& os)
{
    std::vector<std::int32_t> words;
    for (Page& page : mPages) {
        page.headerWord = words.size();
        if (page.compressed) {
            words.push_back(0);  // the compressed size, once known
            words.push_back(std::int32_t(page.bytes));
        } else {
            words.push_back(-std::int32_t(page.bytes));
        }
    }
    mRun = mFrame->reserve(os, std::move(words));
    mFrame->add(*this);
}

void AttributePages::compress(std::size_t p)
{
    const Page& page = mPages[p];
    Body& body = mBodies[p];
    const std::size_t needed = page.bytes + (page.compressed ? BLOSC_MAX_OVERHEAD : 0);
    if (body.capacity < needed) body.data.reset(new char[body.capacity = std::max(needed, kSpareBytes)]);
    if (!page.compressed) {
        mEncode(page.firstLeaf, page.endLeaf, body.data.get());
        body.size = page.bytes;
        return;
    }
    thread_local std::unique_ptr<char[]> values;
    thread_local std::size_t valuesCapacity = 0;
    if (valuesCapacity < page.bytes) values.reset(new char[valuesCapacity = std::max(page.bytes, kPageBytes)]);
    mEncode(page.firstLeaf, page.endLeaf, values.get());
    const int bytes = blosc_compress_ctx(kCompressionLevel, BLOSC_SHUFFLE, mElementBytes, page.bytes, values.get(),
                                         body.data.get(), body.capacity, BLOSC_LZ4_COMPNAME, page.bytes,
                                         /*numinternalthreads=*/1);
    if (valuesCapacity > kPageBytes) values.reset(), valuesCapacity = 0;  // one leaf's page: not kept
    if (bytes <= 0) throw RuntimeError("blosc could not compress a page of " + std::to_string(page.bytes) + " bytes");
    body.size = std::size_t(bytes);
}

void AttributePages::writeBodiesAt(std::size_t leaf, std::ostream& os)
{
    if (mNextPage >= mPages.size() || mPages[mNextPage].firstLeaf != leaf) return;
    mFrame->write(*this, mNextPage++, os);
}

FramePages::~FramePages()
{
    try {
        mAhead.wait();
    } catch (...) {  // the write is already failing
    }
    std::vector<SpareBuffer>().swap(tSpare);
}

std::size_t FramePages::reserve(std::ostream& os, std::vector<std::int32_t> words)
{
    Run run;
    run.at = os.tellp();
    if (run.at < 0) throw RuntimeError("a frame's page headers need a stream that can seek");
    os.write(reinterpret_cast<const char*>(words.data()), std::streamsize(words.size() * sizeof(std::int32_t)));
    run.words = std::move(words);
    mRuns.push_back(std::move(run));
    return mRuns.size() - 1;
}

void FramePages::fill(std::ostream& os) const
{
    for (const Run& run : mRuns) {
        os.seekp(run.at);
        os.write(reinterpret_cast<const char*>(run.words.data()),
                 std::streamsize(run.words.size() * sizeof(std::int32_t)));
    }
    os.seekp(0, std::ios_base::end);
}

void FramePages::add(AttributePages& attribute)
{
    for (std::size_t p = 0; p < attribute.mPages.size(); ++p) mItems.push_back({&attribute, p});
    // Compression starts with the first attribute's pages, while the writer sizes the others.
    if (mAheadEnd == 0) startAhead();
}

void FramePages::startAhead()
{
    const std::size_t first = mAheadEnd, end = std::min(mItems.size(), first + kBatchPages);
    if (first == end) return;
    for (std::size_t k = first; k < end && !tSpare.empty(); ++k) {
        AttributePages::Body& body = mItems[k].attribute->mBodies[mItems[k].page];
        body.data = std::move(tSpare.back().data);
        body.capacity = tSpare.back().capacity;
        tSpare.pop_back();
    }
    mAheadEnd = end;
    // The batch's items by value: the writer appends to mItems while the batch compresses.
    mAhead.run(
        [batch = std::vector<Item>(mItems.begin() + std::ptrdiff_t(first), mItems.begin() + std::ptrdiff_t(end))] {
            forEachIndex(0, batch.size(), [&](std::size_t k) { batch[k].attribute->compress(batch[k].page); });
        });
}

void FramePages::waitAhead()
{
    mAhead.wait();
    mReadyEnd = mAheadEnd;
}

void FramePages::stop() noexcept
{
    try {
        waitAhead();
    } catch (...) {  // the write is already failing
    }
    mItems.resize(std::min(mItems.size(), mNext));
    mReadyEnd = mAheadEnd = mItems.size();
}

void FramePages::forget(const AttributePages& attribute) noexcept
{
    // Written whole, an attribute has nothing in flight or ahead. A write that failed part way
    // stops its pipeline at the attribute's first page not written.
    bool inFlight = false;
    for (std::size_t k = mReadyEnd; k < mAheadEnd; ++k) inFlight = inFlight || mItems[k].attribute == &attribute;
    if (inFlight) {
        try {
            waitAhead();
        } catch (...) {  // the write is already failing
        }
    }
    for (std::size_t k = mNext; k < mItems.size(); ++k) {
        if (mItems[k].attribute != &attribute) continue;
        mItems.resize(k);
        mReadyEnd = std::min(mReadyEnd, k), mAheadEnd = std::min(mAheadEnd, k);
        break;
    }
}

void FramePages::write(AttributePages& attribute, std::size_t page, std::ostream& os)
{
    if (mNext >= mItems.size() || mItems[mNext].attribute != &attribute || mItems[mNext].page != page)
        throw RuntimeError("a frame's pages were asked for out of order");
    if (mNext >= mReadyEnd) {
        if (mAheadEnd == mReadyEnd) startAhead();
        waitAhead();
    }
    if (mAheadEnd == mReadyEnd) startAhead();  // the next batch compresses while this one is written
    ++mNext;
    AttributePages::Body& body = attribute.mBodies[page];
    os.write(body.data.get(), std::streamsize(body.size));
    const AttributePages::Page& p = attribute.mPages[page];
    if (p.compressed) mRuns[attribute.mRun].words[p.headerWord] = std::int32_t(body.size);
    if (body.capacity == kSpareBytes && tSpare.size() < 2 * kBatchPages)
        tSpare.push_back({std::move(body.data), body.capacity});
    body = AttributePages::Body{};
}

}  // namespace windfx
