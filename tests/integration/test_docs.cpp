// The docs stay honest: README.md is a short page that links every page under docs/, every relative
// link and `#anchor` in README.md and docs/**/*.md resolves, and every `arbor SUB ...` line in their
// code blocks names a real subcommand and only flags that `arbor SUB --help` lists. docs/testing.md
// ("The docs test") says what is checked and how a block is exempted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

const fs::path& docs_source_dir() {
  static const fs::path dir = fs::path(ARBOR_SOURCE_DIR).lexically_normal();
  return dir;
}

std::string docs_read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> docs_split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) lines.push_back(line);
  return lines;
}

std::string docs_trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

/// Every .md file under docs/ (recursively), sorted.
std::vector<fs::path> docs_subpages() {
  std::vector<fs::path> pages;
  for (const auto& entry : fs::recursive_directory_iterator(docs_source_dir() / "docs")) {
    if (entry.is_regular_file() && entry.path().extension() == ".md") pages.push_back(entry.path());
  }
  std::sort(pages.begin(), pages.end());
  return pages;
}

/// README.md and every page under docs/.
std::vector<fs::path> docs_all_pages() {
  std::vector<fs::path> pages = {docs_source_dir() / "README.md"};
  for (const fs::path& page : docs_subpages()) pages.push_back(page);
  return pages;
}

/// A page relative to the repository, for messages.
std::string docs_name(const fs::path& page) { return page.lexically_relative(docs_source_dir()).string(); }

struct DocsCodeBlock {
  std::size_t first_line = 0;  ///< 1-based line of the block's first line inside the fence
  std::vector<std::string> lines;
  bool skipped = false;  ///< `<!-- docs-test: skip -->` on the last non-blank line before the fence
};

/// A Markdown page split into its prose (code-block lines blanked, so line numbers stay) and its
/// fenced code blocks.
struct DocsPage {
  std::vector<std::string> prose;
  std::vector<DocsCodeBlock> blocks;
};

DocsPage docs_parse(const fs::path& file) {
  DocsPage page;
  bool in_block = false;
  std::string last_prose;  // the last non-blank prose line
  const std::vector<std::string> lines = docs_split_lines(docs_read(file));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string trimmed = docs_trim(lines[i]);
    const bool fence = trimmed.rfind("```", 0) == 0;
    if (fence && !in_block) {
      DocsCodeBlock block;
      block.first_line = i + 2;
      block.skipped = last_prose == "<!-- docs-test: skip -->";
      page.blocks.push_back(block);
      in_block = true;
    } else if (fence) {
      in_block = false;
    } else if (in_block) {
      page.blocks.back().lines.push_back(lines[i]);
    }
    page.prose.push_back(fence || in_block ? "" : lines[i]);
    if (!fence && !in_block && !trimmed.empty()) last_prose = trimmed;
  }
  return page;
}

/// GitHub's anchor for a heading: lower case, spaces to '-', punctuation dropped except '-' and '_'
/// (backticks too; of non-ASCII text, the General Punctuation block, e.g. an em dash, is dropped).
std::string docs_slug(const std::string& heading) {
  const std::string text = std::regex_replace(heading, std::regex(R"(\[([^\]]*)\]\([^)]*\))"), "$1");
  std::string slug;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const bool punctuation = c == 0xE2 && i + 2 < text.size() &&
                               (static_cast<unsigned char>(text[i + 1]) & 0xFE) == 0x80;  // U+2000-U+207F
      if (punctuation) {
        i += 2;
      } else {
        slug += text[i];
      }
    } else if (std::isalnum(c) != 0 || c == '-' || c == '_') {
      slug += static_cast<char>(std::tolower(c));
    } else if (c == ' ') {
      slug += '-';
    }
  }
  return slug;
}

/// The anchors of a page: its headings' slugs (a repeated one gets -1, -2, ... as on GitHub) and any
/// explicit `<a id="...">` / `<a name="...">`.
const std::set<std::string>& docs_anchors(const fs::path& file) {
  static std::map<fs::path, std::set<std::string>> cache;
  const auto found = cache.find(file);
  if (found != cache.end()) return found->second;
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  static const std::regex heading(R"(^#{1,6}\s+(.*?)\s*#*\s*$)");
  static const std::regex explicit_anchor(R"re(<a\s+(?:id|name)\s*=\s*"([^"]+)")re");
  for (const std::string& line : docs_parse(file).prose) {
    std::smatch m;
    if (std::regex_match(line, m, heading)) {
      const std::string slug = docs_slug(m[1].str());
      const int n = seen[slug]++;
      anchors.insert(n == 0 ? slug : slug + "-" + std::to_string(n));
    }
    for (std::sregex_iterator it(line.begin(), line.end(), explicit_anchor), end; it != end; ++it) {
      anchors.insert((*it)[1].str());
    }
  }
  return cache.emplace(file, anchors).first->second;
}

struct DocsLink {
  std::size_t line = 0;
  std::string target;  ///< as written: path, path#anchor or #anchor
};

/// The targets of a page's Markdown links, `[text](target)` or `[text](target "title")`, in its prose
/// (inline code, which may span lines, left out). A scan rather than a std::regex: libstdc++ matches
/// `[^]]*` by recursion, a frame a character.
std::vector<DocsLink> docs_links(const DocsPage& page) {
  std::string text;
  for (const std::string& line : page.prose) text += line + "\n";
  bool in_code = false;
  for (char& c : text) {
    if (c == '`') {
      in_code = !in_code;
      c = ' ';
    } else if (in_code && c != '\n') {
      c = ' ';
    }
  }
  std::vector<DocsLink> links;
  std::size_t line = 1;
  for (std::size_t i = 0; i + 1 < text.size(); ++i) {
    if (text[i] == '\n') ++line;
    if (text[i] != ']' || text[i + 1] != '(') continue;
    const std::size_t end = text.find_first_of(") \t\n", i + 2);
    if (end == std::string::npos || end == i + 2) continue;
    links.push_back({line, text.substr(i + 2, end - i - 2)});
  }
  return links;
}

bool docs_is_external(const std::string& target) {
  return target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0;
}

/// What `arbor PATH... --help` offers: its --long options and its subcommands.
struct DocsHelp {
  bool ran = false;  ///< exit 0
  std::set<std::string> flags;
  std::set<std::string> subcommands;
  std::string text;
};

/// `arbor PATH --help`, run once per distinct PATH.
const DocsHelp& docs_help(const std::vector<std::string>& path) {
  static std::map<std::vector<std::string>, DocsHelp> cache;
  const auto found = cache.find(path);
  if (found != cache.end()) return found->second;
  std::string command = test::arbor_binary();
  for (const std::string& word : path) command += " " + word;
  const test::CommandResult r = test::run_command(command + " --help");
  DocsHelp help;
  help.ran = r.exit_code == 0;
  help.text = r.out + r.err;
  // CLI11 prints an option's names at two spaces' indent ("  -h,--help", "  --gt TEXT ..."),
  // descriptions further in, and subcommands after "Subcommands:" at two spaces too.
  static const std::regex option(R"(^  (?:-\w,)?(--[A-Za-z][\w-]*))");
  static const std::regex subcommand(R"(^  ([a-z][\w-]*)\s)");
  bool in_subcommands = false;
  for (const std::string& line : docs_split_lines(r.out)) {
    if (!line.empty() && line[0] != ' ') in_subcommands = line.rfind("Subcommands:", 0) == 0;
    std::smatch m;
    if (in_subcommands && std::regex_search(line, m, subcommand)) help.subcommands.insert(m[1].str());
    if (!in_subcommands && std::regex_search(line, m, option)) help.flags.insert(m[1].str());
  }
  return cache.emplace(path, help).first->second;
}

/// A code block's logical lines: a line ending in '\' goes on with the next, and so does an indented
/// line after a non-blank one (how the synopses wrap); `# comments` removed.
std::vector<std::pair<std::size_t, std::string>> docs_logical_lines(const DocsCodeBlock& block) {
  static const std::regex comment(R"((^|\s)#.*$)");
  std::vector<std::pair<std::size_t, std::string>> out;
  bool continues = false;
  for (std::size_t i = 0; i < block.lines.size(); ++i) {
    const bool indented = !block.lines[i].empty() && (block.lines[i][0] == ' ' || block.lines[i][0] == '\t');
    std::string line = docs_trim(std::regex_replace(block.lines[i], comment, ""));
    const bool backslash = !line.empty() && line.back() == '\\';
    if (backslash) line.pop_back();
    if ((continues || indented) && !out.empty() && !docs_trim(out.back().second).empty()) {
      out.back().second += " " + line;
    } else {
      out.emplace_back(block.first_line + i, line);
    }
    continues = backslash;
  }
  return out;
}

/// One `arbor` invocation found in a code block.
struct DocsCommand {
  std::string where;               ///< page:line
  std::vector<std::string> words;  ///< after `arbor`
};

/// The `arbor ...` commands of a logical line: each segment between `&&`, `||`, `;`, ` | ` and ` & `
/// whose first word (after `$`, `time` and VAR=value) is `arbor` or a path ending in `/arbor`.
std::vector<DocsCommand> docs_commands_of(const std::string& where, const std::string& line) {
  std::vector<DocsCommand> commands;
  static const std::regex separator(R"(&&|\|\||;|\s\|\s|\s&(?=\s|$))");
  static const std::regex assignment(R"([A-Z_][A-Z0-9_]*=.*)");
  for (std::sregex_token_iterator it(line.begin(), line.end(), separator, -1), end; it != end; ++it) {
    std::stringstream ss(it->str());
    std::vector<std::string> words;
    for (std::string w; ss >> w;) words.push_back(w);
    std::size_t first = 0;
    while (first < words.size() && (words[first] == "$" || words[first] == "time" || words[first] == "(" ||
                                    std::regex_match(words[first], assignment))) {
      ++first;
    }
    if (first == words.size()) continue;
    std::string program = words[first];
    if (!program.empty() && program[0] == '(') program.erase(0, 1);
    const bool arbor =
        program == "arbor" || (program.size() > 6 && program.substr(program.size() - 6) == "/arbor");
    if (!arbor) continue;
    commands.push_back({where, std::vector<std::string>(words.begin() + first + 1, words.end())});
  }
  return commands;
}

/// Every `arbor` command in the code blocks of README.md and docs/**/*.md, except skipped blocks.
std::vector<DocsCommand> docs_all_commands() {
  std::vector<DocsCommand> commands;
  for (const fs::path& file : docs_all_pages()) {
    for (const DocsCodeBlock& block : docs_parse(file).blocks) {
      if (block.skipped) continue;
      for (const auto& [line_number, line] : docs_logical_lines(block)) {
        const std::string where = docs_name(file) + ":" + std::to_string(line_number);
        for (DocsCommand& c : docs_commands_of(where, line)) commands.push_back(std::move(c));
      }
    }
  }
  return commands;
}

/// The subcommands a command names (`run`; `sensor fit`) into `path`, and in `next` the index of its
/// first word after them. False, with a failure, where a word that must be a subcommand is none.
bool docs_subcommand_path(const DocsCommand& c, std::vector<std::string>& path, std::size_t& next) {
  for (;;) {
    const DocsHelp& help = docs_help(path);
    if (!help.ran) {
      ADD_FAILURE() << "arbor " << test::join(path) << "--help failed:\n" << help.text;
      return false;
    }
    if (help.subcommands.empty() || next == c.words.size() || c.words[next].rfind("-", 0) == 0) return true;
    if (!help.subcommands.count(c.words[next])) {
      ADD_FAILURE() << c.where << ": `" << c.words[next] << "` is not a subcommand of `arbor "
                    << test::join(path) << "`: arbor " << test::join(c.words);
      return false;
    }
    path.push_back(c.words[next++]);
  }
}

TEST(Docs, TheReadmeIsShortHasTheSetUpCommandsAndLinksEveryPage) {
  const fs::path readme = docs_source_dir() / "README.md";
  const std::string text = docs_read(readme);
  EXPECT_LE(test::count_lines(text), 160u) << "README.md is for newcomers: move detail into docs/";

  const DocsPage page = docs_parse(readme);
  std::set<std::string> code;
  for (const DocsCodeBlock& block : page.blocks) {
    for (const std::string& line : block.lines) code.insert(docs_trim(line.substr(0, line.find('#'))));
  }
  EXPECT_TRUE(code.count("make demo")) << "README.md shows no `make demo` in a code block";
  EXPECT_TRUE(code.count("make test")) << "README.md shows no `make test` in a code block";

  std::set<fs::path> linked;
  for (const DocsLink& link : docs_links(page)) {
    if (docs_is_external(link.target)) continue;
    const std::string path = link.target.substr(0, link.target.find('#'));
    if (!path.empty()) linked.insert((docs_source_dir() / path).lexically_normal());
  }
  const std::vector<fs::path> pages = docs_subpages();
  EXPECT_GE(pages.size(), 5u);
  for (const fs::path& p : pages) EXPECT_TRUE(linked.count(p)) << "README.md does not link " << docs_name(p);
}

TEST(Docs, EveryRelativeLinkAndAnchorResolves) {
  std::size_t checked = 0;
  for (const fs::path& file : docs_all_pages()) {
    for (const DocsLink& link : docs_links(docs_parse(file))) {
      if (docs_is_external(link.target)) continue;
      ++checked;
      const std::string where = docs_name(file) + ":" + std::to_string(link.line) + ": " + link.target;
      const auto hash = link.target.find('#');
      const std::string path = link.target.substr(0, hash);
      const fs::path target = path.empty() ? file : (file.parent_path() / path).lexically_normal();
      if (!fs::exists(target)) {
        ADD_FAILURE() << where << ": no such file " << target.string();
        continue;
      }
      if (hash == std::string::npos) continue;
      const std::string anchor = link.target.substr(hash + 1);
      if (target.extension() != ".md") {
        ADD_FAILURE() << where << ": an anchor into a file that is not Markdown";
        continue;
      }
      EXPECT_TRUE(docs_anchors(target).count(anchor))
          << where << ": " << docs_name(target) << " has no heading with the anchor #" << anchor;
    }
  }
  EXPECT_GE(checked, 20u) << "suspiciously few links found";
}

TEST(Docs, EveryArborCommandNamesARealSubcommandAndItsFlags) {
  const std::vector<DocsCommand> commands = docs_all_commands();
  EXPECT_GE(commands.size(), 20u) << "suspiciously few `arbor` commands found in the docs' code blocks";
  const std::regex long_flag(R"((?:^|[\s\[(|,])(--[A-Za-z][\w-]*))");
  for (const DocsCommand& c : commands) {
    std::vector<std::string> path;
    std::size_t next = 0;
    if (!docs_subcommand_path(c, path, next)) continue;
    const DocsHelp& help = docs_help(path);
    std::string rest;
    for (std::size_t i = next; i < c.words.size(); ++i) rest += " " + c.words[i];
    for (std::sregex_iterator it(rest.begin(), rest.end(), long_flag), end; it != end; ++it) {
      const std::string flag = (*it)[1].str();
      EXPECT_TRUE(help.flags.count(flag)) << c.where << ": `arbor " << test::join(path) << "--help` lists no "
                                          << flag << ": arbor " << test::join(c.words);
    }
  }
}

}  // namespace
}  // namespace arbor
