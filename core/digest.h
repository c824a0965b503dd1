#pragma once
// A 64-bit digest of a stream of bytes, to recognise corrupted files and changed inputs (not a
// cryptographic hash). Eight bytes per step, so checking a large resume state costs little next
// to reading it; the same bytes give the same digest however they are split between add() calls.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace windfx {

class Digest {
public:
    Digest& add(const void* data, std::size_t bytes)
    {
        if (bytes == 0) return *this;  // data may be null
        const auto* p = static_cast<const unsigned char*>(data);
        mLength += bytes;
        if (mPending > 0) {  // finish a word begun by the last call
            const std::size_t n = bytes < 8 - mPending ? bytes : 8 - mPending;
            std::memcpy(mWord + mPending, p, n);
            mPending += n, p += n, bytes -= n;
            if (mPending < 8) return *this;
            mixPending();
        }
        for (; bytes >= 8; p += 8, bytes -= 8) {
            std::uint64_t word;
            std::memcpy(&word, p, 8);
            mix(word);
        }
        std::memcpy(mWord, p, bytes);
        mPending = bytes;
        return *this;
    }
    Digest& add(std::string_view text) { return add(text.data(), text.size()); }
    template <class T>
    Digest& addValue(const T& value)
    {
        return add(&value, sizeof(T));
    }

    std::uint64_t value() const
    {
        std::uint64_t tail = 0;
        std::memcpy(&tail, mWord, mPending);
        std::uint64_t h = mState;
        h = (h ^ (tail * 0x9e3779b97f4a7c15ULL)) * 0x100000001b3ULL;
        h ^= mLength * 0xc2b2ae3d27d4eb4fULL;
        h ^= h >> 33, h *= 0xff51afd7ed558ccdULL, h ^= h >> 33;  // the murmur3 finaliser
        return h;
    }

private:
    void mix(std::uint64_t word)
    {
        mState = (mState ^ (word * 0x9e3779b97f4a7c15ULL)) * 0x100000001b3ULL;
        mState ^= mState >> 29;
    }
    void mixPending()
    {
        std::uint64_t word;
        std::memcpy(&word, mWord, 8);
        mix(word);
        mPending = 0;
    }

    std::uint64_t mState = 0xcbf29ce484222325ULL;
    std::uint64_t mLength = 0;
    unsigned char mWord[8] = {};
    std::size_t mPending = 0;
};

}  // namespace windfx
