#include "ftsim/fault_injection/elf_symbols.h"

#include <cxxabi.h>
#include <elf.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <tuple>

#include "ftsim/base/errors.h"

namespace ftsim::fault_injection {
namespace {

// Reads ranges of one file; every range is bounds-checked against the file
// size first, so a truncated or hostile file is an InputError, not a wild
// read.
class ElfFile {
 public:
  explicit ElfFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError(path + ": cannot read ELF file: " + std::strerror(errno));
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }

  template <class T>
  std::vector<T> read(std::uint64_t offset, std::uint64_t count, std::string_view what) {
    if (count > size_ / sizeof(T) + 1 || offset > size_ || count * sizeof(T) > size_ - offset)
      throw InputError(path_ + ": " + std::string(what) + " lies outside the file");
    std::vector<T> out(count);
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(count * sizeof(T)));
    if (!in_) throw InputError(path_ + ": read error in " + std::string(what));
    return out;
  }

  Elf64_Ehdr header() {
    const Elf64_Ehdr h = read<Elf64_Ehdr>(0, 1, "ELF header").front();
    if (std::memcmp(h.e_ident, ELFMAG, SELFMAG) != 0) throw InputError(path_ + ": not an ELF file");
    if (h.e_ident[EI_CLASS] != ELFCLASS64 || h.e_ident[EI_DATA] != ELFDATA2LSB)
      throw InputError(path_ + ": expected a 64-bit little-endian ELF file");
    return h;
  }

  std::vector<Elf64_Shdr> sections(const Elf64_Ehdr& h) {
    if (h.e_shoff == 0) return {};
    if (h.e_shentsize != sizeof(Elf64_Shdr))
      throw InputError(path_ + ": unexpected section header size");
    std::uint64_t count = h.e_shnum;
    // More than SHN_LORESERVE sections: the count is in section 0's sh_size.
    if (count == 0) count = read<Elf64_Shdr>(h.e_shoff, 1, "section header 0").front().sh_size;
    return read<Elf64_Shdr>(h.e_shoff, count, "section headers");
  }

  std::vector<Elf64_Phdr> segments(const Elf64_Ehdr& h) {
    if (h.e_phentsize != sizeof(Elf64_Phdr))
      throw InputError(path_ + ": unexpected program header size");
    return read<Elf64_Phdr>(h.e_phoff, h.e_phnum, "program headers");
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

// The demangled form of a mangled C++ name; other names unchanged.
std::string demangle(const char* name) {
  if (std::strncmp(name, "_Z", 2) != 0) return name;
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> out(abi::__cxa_demangle(name, nullptr, nullptr, &status),
                                             std::free);
  return status == 0 && out ? std::string(out.get()) : std::string(name);
}

bool isJobCode(const std::string& name) {
  return name.starts_with("ftsim::vision::") || name.starts_with("ftsim::nav::");
}

// Where `name`'s parameter list, opened at `open`, closes; npos if never.
std::size_t closingParen(std::string_view name, std::size_t open) {
  int depth = 0;
  for (std::size_t i = open; i < name.size(); ++i) {
    if (name[i] == '(') ++depth;
    if (name[i] == ')' && --depth == 0) return i;
  }
  return std::string_view::npos;
}

// Whether `name` is `base` followed by its parameter list and at most
// qualifiers (" const", " &&"): not a lambda or local entity inside it
// ("…)::{lambda…"), not a compiler clone ("… [clone .cold]").
bool isFunctionNamed(std::string_view name, std::string_view base) {
  if (name.size() <= base.size() || !name.starts_with(base) || name[base.size()] != '(')
    return false;
  const std::size_t close = closingParen(name, base.size());
  if (close == std::string_view::npos) return false;
  const std::string_view rest = name.substr(close + 1);
  return rest.find("::") == std::string_view::npos && rest.find('[') == std::string_view::npos;
}

std::string procPath(pid_t pid, const char* what) {
  return "/proc/" + std::to_string(pid) + "/" + what;
}

}  // namespace

std::vector<CodeFunction> functionSymbols(const std::string& elf_path) {
  ElfFile f(elf_path);
  const Elf64_Ehdr h = f.header();
  const std::vector<Elf64_Shdr> sections = f.sections(h);
  const Elf64_Shdr* table = nullptr;
  for (const Elf64_Shdr& s : sections)
    if (s.sh_type == SHT_SYMTAB) table = &s;
  if (!table)  // stripped: the dynamic symbols are what is left
    for (const Elf64_Shdr& s : sections)
      if (s.sh_type == SHT_DYNSYM) table = &s;
  if (!table) throw InputError(elf_path + ": no symbol table (.symtab or .dynsym)");
  if (table->sh_link >= sections.size() || table->sh_entsize != sizeof(Elf64_Sym))
    throw InputError(elf_path + ": malformed symbol table");
  const Elf64_Shdr& strtab = sections[table->sh_link];
  const std::vector<Elf64_Sym> syms =
      f.read<Elf64_Sym>(table->sh_offset, table->sh_size / sizeof(Elf64_Sym), "symbol table");
  std::vector<char> strings = f.read<char>(strtab.sh_offset, strtab.sh_size, "string table");
  strings.push_back('\0');  // every name ends inside the buffer
  std::vector<CodeFunction> out;
  for (const Elf64_Sym& s : syms) {
    if (ELF64_ST_TYPE(s.st_info) != STT_FUNC || s.st_size == 0 || s.st_shndx == SHN_UNDEF ||
        s.st_name >= strings.size())
      continue;
    out.push_back({demangle(strings.data() + s.st_name), s.st_value, s.st_size});
  }
  return out;
}

std::vector<std::uint8_t> functionCode(const std::string& elf_path, const CodeFunction& fn) {
  ElfFile f(elf_path);
  const Elf64_Ehdr h = f.header();
  for (const Elf64_Phdr& p : f.segments(h)) {
    if (p.p_type != PT_LOAD || fn.address < p.p_vaddr || fn.address - p.p_vaddr >= p.p_filesz)
      continue;
    if (fn.size > p.p_filesz - (fn.address - p.p_vaddr))
      throw InputError(elf_path + ": " + fn.name + " runs past its segment");
    return f.read<std::uint8_t>(p.p_offset + (fn.address - p.p_vaddr), fn.size, "function code");
  }
  throw InputError(elf_path + ": " + fn.name + " is in no loaded segment");
}

std::vector<std::uint64_t> arithmeticOpcodeBits(std::span<const std::uint8_t> code) {
  auto isPrefix = [](std::uint8_t b) { return b == 0x66 || b == 0xf2 || b == 0xf3; };
  std::vector<std::uint64_t> bits;
  for (std::size_t i = 2; i < code.size(); ++i) {
    const std::uint8_t op = code[i];
    if (op < 0x58 || op == 0x5a || op == 0x5b || op > 0x5f || code[i - 1] != 0x0f) continue;
    const std::uint8_t before = code[i - 2];
    if (isPrefix(before) || (before >= 0x40 && before <= 0x4f && i >= 3 && isPrefix(code[i - 3])))
      bits.push_back(8 * static_cast<std::uint64_t>(i));
  }
  return bits;
}

std::vector<CodeFunction> jobCodeFunctions(const std::string& elf_path) {
  // Campaigns ask for every code and register fault; parsing the symbol
  // table of the worker executable costs milliseconds. Cached by the file's
  // identity (device, inode, size, modification time): a rebuilt binary is
  // read again.
  struct stat st {};
  if (::stat(elf_path.c_str(), &st) != 0) throw InputError(elf_path + ": " + std::strerror(errno));
  const auto key =
      std::make_tuple(st.st_dev, st.st_ino, st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec);
  static std::mutex mutex;
  static std::map<decltype(key), std::vector<CodeFunction>> cache;
  {
    std::lock_guard lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second;
  }
  std::vector<CodeFunction> all = functionSymbols(elf_path);
  std::erase_if(all, [](const CodeFunction& fn) { return !isJobCode(fn.name); });
  std::sort(all.begin(), all.end(), [](const CodeFunction& a, const CodeFunction& b) {
    return a.name != b.name ? a.name < b.name : a.address < b.address;
  });
  all.erase(
      std::unique(all.begin(), all.end(),
                  [](const CodeFunction& a, const CodeFunction& b) { return a.name == b.name; }),
      all.end());
  std::lock_guard lock(mutex);
  return cache.emplace(key, std::move(all)).first->second;
}

std::vector<MappedRange> exeMappings(pid_t pid) {
  std::error_code ec;
  const std::string exe = std::filesystem::read_symlink(procPath(pid, "exe"), ec).string();
  if (ec) throw InputError(procPath(pid, "exe") + ": " + ec.message());
  std::ifstream maps(procPath(pid, "maps"));
  if (!maps) throw InputError(procPath(pid, "maps") + ": cannot read");
  std::vector<MappedRange> out;
  std::string line;
  while (std::getline(maps, line)) {
    // start-end perms offset dev inode   path (the path may hold spaces)
    std::istringstream s(line);
    std::string range, perms, offset, dev, inode;
    s >> range >> perms >> offset >> dev >> inode;
    std::string path;
    std::getline(s >> std::ws, path);
    if (path != exe) continue;
    const std::size_t dash = range.find('-');
    if (dash == std::string::npos || perms.size() < 3) continue;
    MappedRange m;
    m.start = std::strtoull(range.c_str(), nullptr, 16);
    m.end = std::strtoull(range.c_str() + dash + 1, nullptr, 16);
    m.offset = std::strtoull(offset.c_str(), nullptr, 16);
    m.executable = perms[2] == 'x';
    out.push_back(m);
  }
  return out;
}

std::uint64_t loadBias(pid_t pid) {
  std::optional<std::uint64_t> mapped;
  for (const MappedRange& m : exeMappings(pid))
    if (m.offset == 0 && !mapped) mapped = m.start;
  const std::string exe = procPath(pid, "exe");
  if (!mapped) throw InputError(procPath(pid, "maps") + ": the executable is not mapped");
  ElfFile f(exe);
  const std::uint64_t page = static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
  for (const Elf64_Phdr& p : f.segments(f.header()))
    if (p.p_type == PT_LOAD && p.p_offset == 0) return *mapped - (p.p_vaddr & ~(page - 1));
  throw InputError(exe + ": no loadable segment at file offset 0");
}

FunctionChoice resolveFunction(const std::vector<CodeFunction>& functions, std::string_view name,
                               std::uint64_t selector) {
  if (functions.empty()) return {std::nullopt, "the executable has no job-code functions"};
  if (name == "*") return {functions[selector % functions.size()], ""};
  for (const CodeFunction& fn : functions)
    if (fn.name == name) return {fn, ""};
  std::vector<const CodeFunction*> matches;
  for (const CodeFunction& fn : functions)
    if (isFunctionNamed(fn.name, name)) matches.push_back(&fn);
  if (matches.size() == 1) return {*matches.front(), ""};
  if (matches.empty()) return {std::nullopt, "no job-code function named " + std::string(name)};
  std::string why = "function " + std::string(name) +
                    " is ambiguous: " + std::to_string(matches.size()) + " overloads (";
  for (std::size_t i = 0; i < matches.size() && i < 3; ++i)
    why += (i ? "; " : "") + matches[i]->name;
  return {std::nullopt, why + (matches.size() > 3 ? "; ...)" : ")")};
}

}  // namespace ftsim::fault_injection
