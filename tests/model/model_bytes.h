// A saved .aam model's bytes with the position of every record, for editing in place, dropping
// or adding records, and the checksum recomputed, so that each edit reaches the loader's checks
// behind the CRC (a file with a bad CRC is refused at the door). Tests only.
#pragma once

#include "aam_model.h"
#include "aamrt/crc32.h"
#include "error.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace aam::test {

class ModelBytes {
public:
    explicit ModelBytes(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) { index(); }

    std::uint64_t rows(const std::string& name) const { return get<std::uint64_t>(header(name).kind_at + 4); }
    std::uint64_t cols(const std::string& name) const { return get<std::uint64_t>(header(name).kind_at + 12); }
    void setRows(const std::string& name, std::uint64_t v) { set(header(name).kind_at + 4, v); }
    void setCols(const std::string& name, std::uint64_t v) { set(header(name).kind_at + 12, v); }
    // The k-th double of an f64 record.
    void setValue(const std::string& name, std::size_t k, double v) { set(header(name).kind_at + 20 + 8 * k, v); }
    double value(const std::string& name, std::size_t k) const { return get<double>(header(name).kind_at + 20 + 8 * k); }
    // The k-th value of an i32 record.
    void setInt(const std::string& name, std::size_t k, std::int32_t v) { set(header(name).kind_at + 20 + 4 * k, v); }
    bool has(const std::string& name) const { return records_.count(name) > 0; }

    // Drops a record (the record count follows).
    void remove(const std::string& name)
    {
        const Header h = header(name);
        bytes_.erase(bytes_.begin() + std::ptrdiff_t(h.start), bytes_.begin() + std::ptrdiff_t(h.end));
        set<std::uint32_t>(12, get<std::uint32_t>(12) - 1);
        index();
    }
    // Adds a 1x1 f64 record after the last one: a record this build does not know.
    void appendScalar(const std::string& name, double v)
    {
        std::vector<std::uint8_t> record;
        auto put = [&](const void* p, std::size_t n) {
            const auto* b = static_cast<const std::uint8_t*>(p);
            record.insert(record.end(), b, b + n);
        };
        const std::uint32_t name_len = std::uint32_t(name.size()), kind = 1;
        const std::uint64_t one = 1;
        put(&name_len, 4), put(name.data(), name.size()), put(&kind, 4), put(&one, 8), put(&one, 8), put(&v, 8);
        bytes_.insert(bytes_.end() - 4, record.begin(), record.end());
        set<std::uint32_t>(12, get<std::uint32_t>(12) + 1);
        index();
    }
    // Where a record's values start, in the file's bytes.
    std::size_t valuesAt(const std::string& name) const { return header(name).kind_at + 20; }

    // The bytes with the trailing CRC-32 recomputed.
    std::vector<std::uint8_t> withCrc() const
    {
        std::vector<std::uint8_t> out = bytes_;
        const std::uint32_t crc = aamrt::crc32(out.data(), out.size() - 4);
        std::memcpy(out.data() + out.size() - 4, &crc, 4);
        return out;
    }

private:
    struct Header {
        std::size_t start, kind_at, end;
    };
    void index()
    {
        records_.clear();
        std::size_t at = 16;
        const std::uint32_t count = get<std::uint32_t>(12);
        for (std::uint32_t i = 0; i < count; ++i) {
            const auto name_len = get<std::uint32_t>(at);
            inside(at + 4, name_len);
            const std::string name(reinterpret_cast<const char*>(&bytes_[at + 4]), name_len);
            Header h{at, at + 4 + name_len, 0};
            const std::uint32_t kind = get<std::uint32_t>(h.kind_at);
            const std::uint64_t element = kind == 1 ? 8 : kind == 2 ? 4 : 1;
            const std::uint64_t values = get<std::uint64_t>(h.kind_at + 4) * get<std::uint64_t>(h.kind_at + 12);
            h.end = h.kind_at + 20 + std::size_t(values * element);
            records_[name] = h;
            at = h.end;
        }
    }
    const Header& header(const std::string& name) const { return records_.at(name); }
    void inside(std::size_t at, std::size_t n) const
    {
        if (at + n > bytes_.size())
            throw std::out_of_range("edit past the end of the model file");
    }
    template <class T>
    T get(std::size_t at) const
    {
        inside(at, sizeof(T));
        T v;
        std::memcpy(&v, bytes_.data() + at, sizeof v);
        return v;
    }
    template <class T>
    void set(std::size_t at, T v)
    {
        inside(at, sizeof(T));
        std::memcpy(bytes_.data() + at, &v, sizeof v);
    }

    std::vector<std::uint8_t> bytes_;
    std::map<std::string, Header> records_;
};

// The loader's message for `bytes`, which must be refused with an aam::Error naming the file.
inline std::string refusal(const std::vector<std::uint8_t>& bytes)
{
    try {
        aam::parseModel(bytes, "edited.aam");
    } catch (const aam::Error& e) {
        const std::string what = e.what();
        CHECK(what.rfind("edited.aam: ", 0) == 0);
        return what;
    }
    FAIL("the edited model loaded");
    return "";
}

}  // namespace aam::test
