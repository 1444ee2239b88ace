#pragma once
// Memory limits for input data. A header may ask for a volume larger than the machine can
// hold; allocating it anyway ends in an OOM kill (Linux overcommits, so the allocation itself
// "succeeds") or a bare std::bad_alloc. Readers therefore compare the bytes they are about to
// allocate with a limit *before* allocating and fail with one line naming the file.
//
// available_memory(): what this process may still use, in bytes — the kernel's MemAvailable
// (/proc/meminfo: free memory plus reclaimable caches), lowered to the room left in the
// process's memory cgroup (v2 memory.max − memory.current, v1 memory.limit_in_bytes −
// memory.usage_in_bytes) where such a limit is set. 0 when nothing can be read (not Linux).
// default_memory_limit(): available_memory(), or no limit (UINT64_MAX) when that is unknown.
// The limit is an option of every read call (ReadOptions::max_memory); the command line's
// global --max-memory sets it.
#include <cstdint>
#include <string>
#include <string_view>

namespace vos {

std::uint64_t available_memory();
std::uint64_t default_memory_limit();

// The process-wide limit (the command line's global --max-memory): once set, every check with
// limit 0 — ReadOptions::max_memory's default, the .vos loader, every big array of the pipeline
// (core/huge_pages.h) — compares against it instead of the available memory. It caps each
// allocation, not their sum: a volume, a model, a sample store, a filtered copy. 0 restores
// the default. memory_limit() is the limit in force (the one set, else default_memory_limit()).
void set_memory_limit(std::uint64_t bytes);
std::uint64_t memory_limit();

// Throws vos::Error(what, "needs <bytes> for <purpose>, more than the memory limit of <limit>")
// if bytes > limit. limit 0 means the process-wide limit if one is set, else default_memory_limit().
void check_memory(std::string_view what, std::uint64_t bytes, std::uint64_t limit, std::string_view purpose);

// "256 MiB", "1.5 GiB", "812 bytes"
std::string memory_text(std::uint64_t bytes);

// Parses "512M", "4G", "1.5GiB", "2000000" (bytes), "80%" (of available_memory()). Throws
// vos::Error(flag, ...) on anything else.
std::uint64_t parse_memory_size(std::string_view text, std::string_view flag = "--max-memory");

}  // namespace vos
