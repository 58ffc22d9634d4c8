// PROTOCOL.md checked against the library, so the document and the code cannot drift: every
// message has a section whose heading (type, kinds) and layout table match the struct, and at
// least one example frame; every example's fields encode to exactly its frame bytes and its
// frame decodes to exactly its fields; the COBS and CRC vectors hold; the error code table
// lists exactly the codes the library knows.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "field_text.hpp"
#include "message_ops.hpp"
#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::kinds_text;
using test::LayoutRow;
using test::parse_value;

std::vector<std::string> document_lines() {
  const std::string path = std::string(AHRS_SOURCE_DIR) + "/protocol/PROTOCOL.md";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

struct Block {
  std::string tag;
  size_t line;  // 1-based line of the opening fence, for messages
  std::vector<std::string> body;
};

std::vector<Block> fenced_blocks(const std::vector<std::string>& lines, const std::string& tag) {
  std::vector<Block> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] != "```" + tag) continue;
    Block b{tag, i + 1, {}};
    for (++i; i < lines.size() && lines[i] != "```"; ++i) b.body.push_back(lines[i]);
    out.push_back(b);
  }
  return out;
}

// Hex bytes separated by blanks; `a..b` is the run from a to b.
bool parse_bytes(const std::string& text, std::vector<uint8_t>& out) {
  std::istringstream in(text);
  for (std::string tok; in >> tok;) {
    const size_t dots = tok.find("..");
    if (dots != std::string::npos) {
      uint8_t a = 0, b = 0;
      if (!parse_value("0x" + tok.substr(0, dots), a) || !parse_value("0x" + tok.substr(dots + 2), b) || a > b)
        return false;
      for (int v = a; v <= b; ++v) out.push_back(static_cast<uint8_t>(v));
    } else {
      uint8_t v = 0;
      if (tok.size() != 2 || !parse_value("0x" + tok, v)) return false;
      out.push_back(v);
    }
  }
  return true;
}

struct Example {
  size_t line = 0;
  std::map<std::string, std::string> fields;  // everything but the frame
  std::vector<std::string> order;
  std::vector<uint8_t> frame;
};

Example parse_example(const Block& b) {
  Example e;
  e.line = b.line;
  bool in_frame = false;
  std::string hex;
  for (const std::string& raw : b.body) {
    if (in_frame) {
      hex += " " + raw;
      continue;
    }
    const size_t colon = raw.find(": ");
    const std::string key = colon == std::string::npos ? trim(raw) : raw.substr(0, colon);
    if (key == "frame:") {
      in_frame = true;
      continue;
    }
    EXPECT_NE(colon, std::string::npos) << "PROTOCOL.md line " << b.line << ": no ': ' in " << raw;
    if (colon == std::string::npos) continue;
    std::string value = trim(raw.substr(colon + 2));
    // Comments start with '#', except inside a quoted string.
    if (!value.empty() && value[0] == '"') {
      value = value.substr(0, value.find('"', 1) + 1);
    } else if (value.find('#') != std::string::npos) {
      value = trim(value.substr(0, value.find('#')));
    }
    EXPECT_TRUE(e.fields.emplace(key, value).second) << "line " << b.line << ": duplicate " << key;
    e.order.push_back(key);
  }
  EXPECT_TRUE(parse_bytes(hex, e.frame)) << "PROTOCOL.md line " << b.line << ": bad frame hex";
  return e;
}

Kind kind_named(const std::string& s) {
  if (s == "request") return Kind::request;
  if (s == "reply") return Kind::reply;
  if (s == "event") return Kind::event;
  return static_cast<Kind>(0xff);
}

void check_example(const test::MessageOps& op, const Example& e) {
  SCOPED_TRACE("PROTOCOL.md example at line " + std::to_string(e.line) + " (" + op.name + ")");
  const Kind kind = kind_named(e.fields.at("kind"));
  ASSERT_TRUE(is_valid(kind)) << "kind: " << e.fields.at("kind");
  ASSERT_NE(op.kinds & kind_bit(kind), 0) << op.name << " cannot be a " << e.fields.at("kind");
  uint32_t session = 0, seq = 0;
  ASSERT_TRUE(parse_value(e.fields.at("session"), session));
  ASSERT_TRUE(parse_value(e.fields.at("seq"), seq));

  // Encode: the document's fields give exactly the document's bytes.
  EncodedFrame ef;
  test::Values from_doc;
  ASSERT_EQ(op.encode_text(e.fields, kind, session, seq, ef, from_doc), "");
  EXPECT_EQ(test::bytes_of(ef), e.frame);

  // The field names listed are exactly the message's, in wire order.
  std::vector<std::string> expected = {"message", "kind", "session", "seq"};
  for (const auto& kv : from_doc) expected.push_back(kv.first);
  EXPECT_EQ(e.order, expected);

  // Decode: the document's bytes are one frame, at the last byte, holding the document's fields.
  FrameDecoder d;
  int frames = 0;
  for (size_t i = 0; i < e.frame.size(); ++i) {
    const FeedResult r = d.feed(e.frame[i]);
    ASSERT_NE(r, FeedResult::error) << "byte " << i << ": " << status_text(d.last_error());
    if (r != FeedResult::frame) continue;
    ++frames;
    EXPECT_EQ(i + 1, e.frame.size());
    const FrameHeader& h = d.frame().header;
    EXPECT_EQ(h.type, op.type);
    EXPECT_EQ(h.kind, kind);
    EXPECT_EQ(h.session, session);
    EXPECT_EQ(h.seq, seq);
    test::Values decoded;
    ASSERT_EQ(op.decode_text(d.frame(), decoded), Status::ok);
    EXPECT_EQ(decoded, from_doc);
  }
  EXPECT_EQ(frames, 1);
}

TEST(Document, EveryExampleFrameMatchesTheLibrary) {
  const auto lines = document_lines();
  const auto blocks = fenced_blocks(lines, "ahrs-example");
  const auto& ops = test::all_message_ops();
  ASSERT_GE(blocks.size(), ops.size());
  std::set<std::string> covered;
  for (const Block& b : blocks) {
    const Example e = parse_example(b);
    ASSERT_TRUE(e.fields.count("message") && e.fields.count("kind") && e.fields.count("session") &&
                e.fields.count("seq"))
        << "PROTOCOL.md line " << b.line << ": message, kind, session and seq are required";
    const std::string name = e.fields.at("message");
    bool known = false;
    for (const auto& op : ops) {
      if (name != op.name) continue;
      known = true;
      check_example(op, e);
    }
    EXPECT_TRUE(known) << "PROTOCOL.md line " << b.line << ": unknown message " << name;
    covered.insert(name);
  }
  for (const auto& op : ops) EXPECT_TRUE(covered.count(op.name)) << "PROTOCOL.md has no example of " << op.name;
}

struct Section {
  size_t line = 0;
  std::string type_hex;
  std::string kinds;
  std::vector<LayoutRow> rows;
};

// "#### `name` — 0xNN kinds" sections and the table rows under them.
std::map<std::string, Section> message_sections(const std::vector<std::string>& lines) {
  std::map<std::string, Section> out;
  const std::string dash = " \xE2\x80\x94 0x";  // " — 0x"
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.rfind("#### `", 0) != 0) continue;
    const size_t end = l.find('`', 6);
    const size_t d = l.find(dash);
    EXPECT_TRUE(end != std::string::npos && d == end + 1) << "PROTOCOL.md line " << i + 1 << ": " << l;
    if (end == std::string::npos || d != end + 1) continue;
    Section s;
    s.line = i + 1;
    s.type_hex = l.substr(d + dash.size() - 2, 4);
    s.kinds = trim(l.substr(d + dash.size() + 2));
    for (size_t j = i + 1; j < lines.size() && lines[j].rfind('#', 0) != 0; ++j) {
      const std::string& r = lines[j];
      if (r.rfind("| ", 0) != 0 || r.rfind("| Offset", 0) == 0) continue;
      // Split on unescaped '|'.
      std::vector<std::string> cells;
      std::string cell;
      for (size_t k = 1; k < r.size(); ++k) {
        if (r[k] == '|' && r[k - 1] != '\\') {
          cells.push_back(trim(cell));
          cell.clear();
        } else {
          cell += r[k];
        }
      }
      EXPECT_EQ(cells.size(), 5u) << "PROTOCOL.md line " << j + 1 << ": a layout row has 5 columns";
      if (cells.size() < 3) continue;
      std::string field = cells[1];
      if (field.size() >= 2 && field.front() == '`' && field.back() == '`') field = field.substr(1, field.size() - 2);
      s.rows.push_back({cells[0], field, cells[2]});
    }
    EXPECT_TRUE(out.emplace(l.substr(6, end - 6), s).second) << "duplicate section " << l;
  }
  return out;
}

TEST(Document, EveryMessageHasASectionWithItsExactLayout) {
  const auto sections = message_sections(document_lines());
  size_t matched = 0;
  for (const auto& op : test::all_message_ops()) {
    const auto it = sections.find(op.name);
    ASSERT_NE(it, sections.end()) << "PROTOCOL.md has no section #### `" << op.name << "`";
    const Section& s = it->second;
    SCOPED_TRACE("PROTOCOL.md section at line " + std::to_string(s.line));
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned>(op.type));
    EXPECT_EQ(s.type_hex, hex);
    EXPECT_EQ(s.kinds, kinds_text(op.kinds));
    EXPECT_EQ(s.rows, op.layout());
    ++matched;
  }
  EXPECT_EQ(matched, sections.size()) << "a section names no registered message";
}

TEST(Document, CobsVectors) {
  const auto blocks = fenced_blocks(document_lines(), "ahrs-cobs");
  ASSERT_EQ(blocks.size(), 1u);
  ASSERT_GE(blocks[0].body.size(), 10u);
  for (const std::string& l : blocks[0].body) {
    SCOPED_TRACE(l);
    const size_t arrow = l.find("->");
    ASSERT_NE(arrow, std::string::npos);
    std::vector<uint8_t> raw, stuffed;
    ASSERT_TRUE(parse_bytes(l.substr(0, arrow), raw));
    ASSERT_TRUE(parse_bytes(l.substr(arrow + 2), stuffed));
    std::vector<uint8_t> out(cobs_max_encoded(raw.size()));
    size_t n = 0;
    ASSERT_EQ(cobs_encode(raw.data(), raw.size(), out.data(), out.size(), n), Status::ok);
    out.resize(n);
    EXPECT_EQ(out, stuffed);
    std::vector<uint8_t> back(raw.size() + 1);
    ASSERT_EQ(cobs_decode(stuffed.data(), stuffed.size(), back.data(), back.size(), n), Status::ok);
    back.resize(n);
    EXPECT_EQ(back, raw);
  }
}

TEST(Document, CrcVectors) {
  const auto blocks = fenced_blocks(document_lines(), "ahrs-crc");
  ASSERT_EQ(blocks.size(), 1u);
  ASSERT_GE(blocks[0].body.size(), 1u);
  bool check_value_listed = false;
  for (const std::string& l : blocks[0].body) {
    SCOPED_TRACE(l);
    const size_t arrow = l.find("->");
    ASSERT_NE(arrow, std::string::npos);
    const std::string in = trim(l.substr(0, arrow));
    uint32_t expected = 0;
    ASSERT_TRUE(parse_value(trim(l.substr(arrow + 2)), expected));
    std::vector<uint8_t> data;
    if (in.front() == '"') {
      data.assign(in.begin() + 1, in.end() - 1);
      check_value_listed |= in == "\"123456789\"" && expected == kCrc32cCheck;
    } else if (in.find(" x ") != std::string::npos) {
      unsigned count = 0;
      uint8_t byte = 0;
      ASSERT_TRUE(parse_value(in.substr(0, in.find(" x ")), count));
      ASSERT_TRUE(parse_value("0x" + in.substr(in.find(" x ") + 3), byte));
      data.assign(count, byte);
    } else {
      ASSERT_TRUE(parse_bytes(in, data));
    }
    EXPECT_EQ(crc32c(data.data(), data.size()), expected);
  }
  EXPECT_TRUE(check_value_listed);
}

// The table's codes are the library's, each under the library's identifier (error_code_name,
// which the daemon's JSON writes).
TEST(Document, ErrorCodeTableListsExactlyTheLibrarysCodes) {
  const auto lines = document_lines();
  std::set<int> documented;
  bool in_section = false;
  for (const std::string& l : lines) {
    if (l.rfind("## ", 0) == 0) in_section = l.rfind("## 13. Error codes", 0) == 0;
    if (!in_section || l.rfind("| 0x", 0) != 0) continue;
    const size_t bar = l.find('|', 2);
    unsigned code = 0;
    ASSERT_TRUE(parse_value(trim(l.substr(2, bar - 2)), code)) << l;
    EXPECT_TRUE(documented.insert(static_cast<int>(code)).second) << "duplicate " << l;
    const std::string name = trim(l.substr(bar + 1, l.find('|', bar + 1) - bar - 1));
    EXPECT_EQ(name, error_code_name(static_cast<ErrorCode>(code))) << l;
  }
  std::set<int> library;
  for (int v = 0; v < 256; ++v)
    if (is_valid(static_cast<ErrorCode>(v))) library.insert(v);
  EXPECT_EQ(documented, library);
}

// Section 7: every type byte the board does not implement, 0x00 and 0xff included, is answered
// with a nack naming it, so a nack must be able to carry any type in request_type.
TEST(Document, ANackCanNameEveryTypeByte) {
  std::string text;
  for (const std::string& l : document_lines()) text += l + "\n";
  EXPECT_NE(text.find("0x00 and 0xff included; `nack.request_type` repeats it"), std::string::npos);
  for (int type = 0; type < 256; ++type) {
    Nack n;
    n.request_type = static_cast<MsgType>(type);
    n.code = ErrorCode::unknown_message;
    EncodedFrame f;
    ASSERT_EQ(encode_reply(n, FrameHeader{}, f), Status::ok) << type;
    FrameDecoder d;
    FeedResult r = FeedResult::none;
    for (size_t i = 0; i < f.size; ++i) r = d.feed(f.bytes[i]);
    ASSERT_EQ(r, FeedResult::frame) << type;
    Nack back;
    ASSERT_EQ(decode_message(d.frame(), back), Status::ok) << type;
    EXPECT_EQ(static_cast<int>(back.request_type), type);
  }
}

}  // namespace
}  // namespace ahrs::protocol
