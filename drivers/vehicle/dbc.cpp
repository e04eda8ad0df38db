// DBC parser (start-up only). A small tokenizer keeps line and column of every token so each
// refusal points at the exact place in the file.
#include "drivers/vehicle/dbc.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace traverse::drivers::vehicle {

std::size_t bytes_needed(const DbcSignal& signal) {
  if (signal.byte_order == ByteOrder::kIntel)
    return (static_cast<std::size_t>(signal.start_bit) + signal.length + 7) / 8;
  const std::size_t msb = (signal.start_bit / 8u) * 8u + (7u - signal.start_bit % 8u);
  const std::size_t lsb = msb + signal.length - 1;
  return lsb / 8 + 1;
}

namespace {

enum class TokenKind : std::uint8_t { kWord, kString, kPunct, kEnd };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;  // strings without their quotes
  int line = 0;
  int column = 0;
  bool is(std::string_view word) const { return kind != TokenKind::kString && text == word; }
};

bool is_punct(char c) {
  return c == ':' || c == '|' || c == '@' || c == '(' || c == ')' || c == '[' || c == ']' ||
         c == ',' || c == ';';
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  const Token& peek() {
    if (!has_peek_) {
      peeked_ = scan();
      has_peek_ = true;
    }
    return peeked_;
  }
  Token next() {
    Token t = peek();
    has_peek_ = false;
    return t;
  }
  bool unterminated_string() const { return unterminated_; }

 private:
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  Token scan() {
    while (pos_ < text_.size() && static_cast<unsigned char>(text_[pos_]) <= ' ')
      advance();
    Token t;
    t.line = line_;
    t.column = column_;
    if (pos_ >= text_.size())
      return t;
    const char c = text_[pos_];
    if (c == '"') {
      advance();
      const std::size_t begin = pos_;
      while (pos_ < text_.size() && text_[pos_] != '"') {
        if (text_[pos_] == '\\' && pos_ + 1 < text_.size())
          advance();
        advance();
      }
      if (pos_ >= text_.size())
        unterminated_ = true;
      t.kind = TokenKind::kString;
      t.text = text_.substr(begin, pos_ - begin);
      if (pos_ < text_.size())
        advance();
      return t;
    }
    if (is_punct(c)) {
      t.kind = TokenKind::kPunct;
      t.text = text_.substr(pos_, 1);
      advance();
      return t;
    }
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && static_cast<unsigned char>(text_[pos_]) > ' ' &&
           !is_punct(text_[pos_]) && text_[pos_] != '"')
      advance();
    t.kind = TokenKind::kWord;
    t.text = text_.substr(begin, pos_ - begin);
    return t;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  Token peeked_;
  bool has_peek_ = false;
  bool unterminated_ = false;
};

template <class T>
bool parse_integer(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, out);
  return result.ec == std::errc() && result.ptr == end;
}

enum class NumberText : std::uint8_t { kFinite, kNotFinite, kNotANumber };

// from_chars reads "nan", "inf" and "infinity" (any case) and reports 1e400 as out of range; a
// DBC number is a finite double or it is refused, so no NaN reaches the codec's integer casts.
NumberText parse_double(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+')
    text.remove_prefix(1);
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, out);
  if (result.ptr != end ||
      (result.ec != std::errc() && result.ec != std::errc::result_out_of_range))
    return NumberText::kNotANumber;
  if (result.ec == std::errc::result_out_of_range || !std::isfinite(out))
    return NumberText::kNotFinite;
  return NumberText::kFinite;
}

// Shortest text of a double for messages.
std::string number_text(double value) {
  std::array<char, 32> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

constexpr std::string_view kIndependentSignalsId = "3221225472";

// Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on "'" + std::string(s).
std::string quoted(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

}  // namespace

// Fills a Dbc; every failure sets `error` once and returns false up the call chain.
class DbcParser {
 public:
  DbcParser(Dbc& dbc, std::string_view text, const std::string& source, rcs::ConfigError& error)
      : dbc_(dbc), lex_(text), source_(source), error_(error) {}

  bool run() {
    while (true) {
      const Token t = lex_.next();
      if (t.kind == TokenKind::kEnd)
        break;
      if (!statement(t))
        return false;
    }
    if (lex_.unterminated_string())
      return fail_at(lex_.peek(), "unterminated string");
    return finish_message() && finish();
  }

 private:
  bool fail_at(const Token& t, std::string reason) {
    error_ = rcs::ConfigError{source_, t.line, t.column, "", std::move(reason)};
    return false;
  }

  bool expect(std::string_view punct, const char* what) {
    const Token t = lex_.next();
    if (!t.is(punct))
      return fail_at(
          t, std::string("expected '") + std::string(punct) + "' " + what +
                 (t.kind == TokenKind::kEnd ? " (end of file)" : ", got " + quoted(t.text)));
    return true;
  }

  bool word(Token& out, const char* what) {
    out = lex_.next();
    if (out.kind != TokenKind::kWord)
      return fail_at(out, std::string("expected ") + what);
    return true;
  }

  template <class T>
  bool integer(T& out, const char* what) {
    Token t;
    if (!word(t, what))
      return false;
    if (!parse_integer(t.text, out))
      return fail_at(t, std::string("expected ") + what + ", got " + quoted(t.text));
    return true;
  }

  bool number(double& out, const char* what, std::string_view signal_name) {
    Token t;
    if (!word(t, what))
      return false;
    switch (parse_double(t.text, out)) {
      case NumberText::kFinite:
        return true;
      case NumberText::kNotFinite:
        return fail_at(t, "signal " + quoted(signal_name) + ": " + what +
                              " must be a finite number, got " + quoted(t.text));
      case NumberText::kNotANumber:
        break;
    }
    return fail_at(t, std::string("expected ") + what + ", got " + quoted(t.text));
  }

  // The physical values of the signal's smallest and largest raw values must be finite doubles,
  // or decode gives inf and encode divides into values no integer holds.
  bool encodable_range(const Token& sg, const DbcSignal& s) {
    const double low = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0.0;  // exact powers of two
    const double high =
        s.is_signed ? std::ldexp(1.0, s.length - 1) - 1.0 : std::ldexp(1.0, s.length) - 1.0;
    const double a = low * s.factor + s.offset;
    const double b = high * s.factor + s.offset;
    if (!std::isfinite(a) || !std::isfinite(b))
      return fail_at(sg, "signal " + quoted(s.name.view()) + ": the physical range of its " +
                             std::to_string(s.length) + "-bit raw values with factor " +
                             number_text(s.factor) + " and offset " + number_text(s.offset) +
                             " does not fit a double");
    if (s.has_limits() && s.minimum > s.maximum)
      return fail_at(sg, "signal " + quoted(s.name.view()) + ": minimum " + number_text(s.minimum) +
                             " is above its maximum " + number_text(s.maximum));
    return true;
  }

  bool skip_to_semicolon(const Token& start) {
    while (true) {
      const Token t = lex_.next();
      if (t.kind == TokenKind::kEnd)
        return fail_at(start, "statement " + quoted(start.text) + " has no closing ';'");
      if (t.is(";"))
        return true;
    }
  }

  void skip_rest_of_line(int line) {
    while (lex_.peek().kind != TokenKind::kEnd && lex_.peek().line == line)
      lex_.next();
  }

  // Node index for a name, adding it; kNoIndex for Vector__XXX (no node).
  bool node(const Token& t, std::uint16_t& index) {
    index = kNoIndex;
    if (t.text == "Vector__XXX")
      return true;
    for (std::size_t i = 0; i < dbc_.nodes_.size(); ++i) {
      if (dbc_.nodes_[i].view() == t.text) {
        index = static_cast<std::uint16_t>(i);
        return true;
      }
    }
    DbcName name;
    if (!name.assign(t.text))
      return fail_at(t, "node name longer than kMaxNameLength (63)");
    if (!dbc_.nodes_.push_back(name))
      return fail_at(t, "more nodes than kMaxNodes (" + std::to_string(kMaxNodes) + ")");
    index = static_cast<std::uint16_t>(dbc_.nodes_.size() - 1);
    return true;
  }

  bool frame_id(const Token& t, std::uint32_t& id, bool& extended) {
    std::uint64_t raw = 0;
    if (!parse_integer(t.text, raw) || raw > 0xFFFFFFFFull)
      return fail_at(t, "expected a message id, got " + quoted(t.text));
    extended = (raw & kDbcExtendedFlag) != 0;
    id = static_cast<std::uint32_t>(raw & ~static_cast<std::uint64_t>(kDbcExtendedFlag));
    if (!extended && id > kMaxStandardId)
      return fail_at(t, "standard id " + std::to_string(id) +
                            " does not fit 11 bits (extended ids carry 0x80000000)");
    if (extended && id > kMaxExtendedId)
      return fail_at(t, "extended id does not fit 29 bits");
    return true;
  }

  DbcMessage* message_by_id(std::uint32_t id, bool extended) {
    for (DbcMessage& m : messages_)
      if (m.id == id && m.extended == extended)
        return &m;
    return nullptr;
  }

  DbcSignal* signal_by_name(const DbcMessage& m, std::string_view name) {
    for (std::size_t i = 0; i < m.signal_count; ++i)
      if (signals_[m.first_signal + i].name.view() == name)
        return &signals_[m.first_signal + i];
    return nullptr;
  }

  bool statement(const Token& t) {
    if (t.kind != TokenKind::kWord)
      return fail_at(t, "expected a keyword, got " + quoted(t.text));
    if (t.text == "BO_")
      return finish_message() && message(t);
    if (t.text == "SG_") {
      if (!in_message_)
        return fail_at(t, "SG_ outside a BO_ message");
      return signal(t);
    }
    if (!finish_message())
      return false;
    if (t.text == "VERSION") {
      const Token v = lex_.next();
      if (v.kind != TokenKind::kString)
        return fail_at(v, "expected the VERSION string");
      return true;
    }
    if (t.text == "NS_") {
      // The symbol list is the indented lines that follow.
      if (!expect(":", "after NS_"))
        return false;
      while (lex_.peek().kind == TokenKind::kWord && lex_.peek().column > 1)
        lex_.next();
      return true;
    }
    if (t.text == "BS_") {
      if (!expect(":", "after BS_"))
        return false;
      skip_rest_of_line(t.line);
      return true;
    }
    if (t.text == "BU_") {
      if (!expect(":", "after BU_"))
        return false;
      while (lex_.peek().kind == TokenKind::kWord && lex_.peek().line == t.line) {
        std::uint16_t index = 0;
        if (!node(lex_.next(), index))
          return false;
      }
      return true;
    }
    if (t.text == "VAL_")
      return value_descriptions(t);
    if (t.text == "SG_MUL_VAL_")
      return mux_values(t);
    if (t.text == "SIG_VALTYPE_")
      return value_type(t);
    // CM_, BA_DEF_, BA_, BA_DEF_DEF_, VAL_TABLE_, BO_TX_BU_, SIG_GROUP_, EV_, ... are tolerated.
    return skip_to_semicolon(t);
  }

  bool message(const Token& bo) {
    Token id_token;
    if (!word(id_token, "a message id"))
      return false;
    DbcMessage m;
    // Vector's placeholder for signals without a message (0xC0000000): not a frame on the bus.
    const bool placeholder = id_token.text == kIndependentSignalsId;
    if (!placeholder && !frame_id(id_token, m.id, m.extended))
      return false;
    Token name;
    if (!word(name, "a message name"))
      return false;
    if (!expect(":", "after the message name"))
      return false;
    unsigned dlc = 0;
    if (!integer(dlc, "the message length (DLC)"))
      return false;
    Token sender;
    if (!word(sender, "the sending node"))
      return false;
    if (placeholder) {
      skip_message_ = true;
      in_message_ = true;
      return true;
    }
    if (dlc > kMaxFrameBytes)
      return fail_at(bo, "message " + quoted(name.text) + " has DLC " + std::to_string(dlc) +
                             "; classic CAN frames carry at most 8 bytes");
    if (!m.name.assign(name.text))
      return fail_at(name, "message name longer than kMaxNameLength (63)");
    if (message_by_id(m.id, m.extended) != nullptr)
      return fail_at(id_token, "message id " + std::to_string(m.id) + " defined twice");
    m.dlc = static_cast<std::uint8_t>(dlc);
    m.line = bo.line;
    m.first_signal = static_cast<std::uint16_t>(signals_.size());
    if (!node(sender, m.sender))
      return false;
    if (messages_.size() >= kMaxMessages)
      return fail_at(bo, "more messages than kMaxMessages (" + std::to_string(kMaxMessages) + ")");
    messages_.push_back(m);
    in_message_ = true;
    skip_message_ = false;
    message_token_ = bo;
    return true;
  }

  bool signal(const Token& sg) {
    DbcSignal s;
    Token name;
    if (!word(name, "a signal name"))
      return false;
    if (!s.name.assign(name.text))
      return fail_at(name, "signal name longer than kMaxNameLength (63)");
    Token t = lex_.next();
    if (t.kind == TokenKind::kWord) {
      if (t.text == "M") {
        s.mux = MuxRole::kMultiplexor;
      } else if (t.text.size() >= 2 && t.text[0] == 'm') {
        std::string_view digits = t.text.substr(1);
        if (digits.back() == 'M')
          return fail_at(t, "nested multiplexing (" + quoted(t.text) + ") is not supported");
        if (!parse_integer(digits, s.mux_value))
          return fail_at(t, "bad multiplexer indicator " + quoted(t.text));
        s.mux = MuxRole::kMultiplexed;
      } else {
        return fail_at(t, "bad multiplexer indicator " + quoted(t.text));
      }
      t = lex_.next();
    }
    if (!t.is(":"))
      return fail_at(t, "expected ':' after signal " + quoted(name.text));
    unsigned start = 0;
    unsigned length = 0;
    if (!integer(start, "the start bit") || !expect("|", "after the start bit") ||
        !integer(length, "the signal length") || !expect("@", "before the byte order"))
      return false;
    Token order;
    if (!word(order, "byte order and sign, such as 1+"))
      return false;
    if (order.text.size() != 2 || (order.text[0] != '0' && order.text[0] != '1') ||
        (order.text[1] != '+' && order.text[1] != '-'))
      return fail_at(order, "expected byte order (0 Motorola, 1 Intel) and sign (+ or -), got " +
                                quoted(order.text));
    s.byte_order = order.text[0] == '1' ? ByteOrder::kIntel : ByteOrder::kMotorola;
    s.is_signed = order.text[1] == '-';
    if (!expect("(", "before factor") || !number(s.factor, "the factor", name.text) ||
        !expect(",", "between factor and offset") || !number(s.offset, "the offset", name.text) ||
        !expect(")", "after the offset") || !expect("[", "before minimum") ||
        !number(s.minimum, "the minimum", name.text) ||
        !expect("|", "between minimum and maximum") ||
        !number(s.maximum, "the maximum", name.text) || !expect("]", "after the maximum"))
      return false;
    const Token unit = lex_.next();
    if (unit.kind != TokenKind::kString)
      return fail_at(unit, "expected the unit string");
    if (!s.unit.assign(unit.text))
      return fail_at(unit, "unit longer than kMaxUnitLength (15)");
    while (lex_.peek().kind != TokenKind::kEnd && lex_.peek().line == sg.line) {
      const Token r = lex_.next();
      if (r.is(","))
        continue;
      if (r.kind != TokenKind::kWord)
        return fail_at(r, "expected a receiving node");
      std::uint16_t index = 0;
      if (!node(r, index))
        return false;
      if (index != kNoIndex)
        s.receivers |= 1u << index;
    }
    if (skip_message_)
      return true;
    if (length < 1 || length > 64)
      return fail_at(sg, "signal " + quoted(name.text) + " has length " + std::to_string(length) +
                             "; lengths are 1..64 bits");
    if (start > 63)
      return fail_at(sg, "signal " + quoted(name.text) + " has start bit " + std::to_string(start) +
                             "; an 8-byte frame has bits 0..63");
    if (s.factor == 0.0)
      return fail_at(sg, "signal " + quoted(name.text) + " has factor 0");
    s.start_bit = static_cast<std::uint8_t>(start);
    s.length = static_cast<std::uint8_t>(length);
    s.line = sg.line;
    if (!encodable_range(sg, s))
      return false;
    DbcMessage& m = messages_[messages_.size() - 1];
    s.message = static_cast<std::uint16_t>(messages_.size() - 1);
    const bool intel = s.byte_order == ByteOrder::kIntel;
    const std::size_t msb = (start / 8u) * 8u + (7u - start % 8u);
    if ((intel && start + length > 64) || (!intel && msb + length > 64) || bytes_needed(s) > m.dlc)
      return fail_at(sg, "signal " + quoted(name.text) + " (start bit " + std::to_string(start) +
                             ", length " + std::to_string(length) +
                             (intel ? ", Intel" : ", Motorola") + ") lies outside message " +
                             quoted(m.name.view()) + " of " + std::to_string(m.dlc) + " bytes");
    if (signal_by_name(m, s.name.view()) != nullptr)
      return fail_at(name, "signal " + quoted(name.text) + " defined twice in message " +
                               quoted(m.name.view()));
    if (m.signal_count >= kMaxSignalsPerMessage)
      return fail_at(sg, "message " + quoted(m.name.view()) +
                             " has more signals than kMaxSignalsPerMessage (" +
                             std::to_string(kMaxSignalsPerMessage) + ")");
    if (s.mux == MuxRole::kMultiplexor) {
      if (m.multiplexor != kNoIndex)
        return fail_at(sg, "message " + quoted(m.name.view()) + " has two multiplexors");
      m.multiplexor = m.signal_count;
    }
    if (signals_.size() >= kMaxSignals)
      return fail_at(sg, "more signals than kMaxSignals (" + std::to_string(kMaxSignals) + ")");
    signals_.push_back(s);
    ++m.signal_count;
    return true;
  }

  // Checks of a message that need all its signals.
  bool finish_message() {
    if (!in_message_)
      return true;
    in_message_ = false;
    if (skip_message_)
      return true;
    const DbcMessage& m = messages_[messages_.size() - 1];
    for (std::size_t i = 0; i < m.signal_count; ++i) {
      if (signals_[m.first_signal + i].mux == MuxRole::kMultiplexed && m.multiplexor == kNoIndex)
        return fail_at(message_token_, "message " + quoted(m.name.view()) +
                                           " has multiplexed signals but no multiplexor (M)");
    }
    return true;
  }

  bool lookup_signal(const Token& id_token, const Token& name, DbcSignal*& out) {
    std::uint32_t id = 0;
    bool extended = false;
    if (!frame_id(id_token, id, extended))
      return false;
    DbcMessage* m = message_by_id(id, extended);
    if (m == nullptr)
      return fail_at(id_token, "no message with id " + std::string(id_token.text));
    out = signal_by_name(*m, name.text);
    if (out == nullptr)
      return fail_at(name,
                     "message " + quoted(m->name.view()) + " has no signal " + quoted(name.text));
    return true;
  }

  // VAL_ id signal value "text" ... ;
  bool value_descriptions(const Token& val) {
    if (lex_.peek().kind == TokenKind::kWord && !lex_.peek().text.empty() &&
        (lex_.peek().text[0] < '0' || lex_.peek().text[0] > '9'))
      return skip_to_semicolon(val);  // values of an environment variable
    Token id_token;
    Token name;
    if (!word(id_token, "a message id") || !word(name, "a signal name"))
      return false;
    if (id_token.text == kIndependentSignalsId)
      return skip_to_semicolon(val);
    DbcSignal* s = nullptr;
    if (!lookup_signal(id_token, name, s))
      return false;
    // A repeated VAL_ replaces the earlier one.
    s->first_value = static_cast<std::uint16_t>(values_.size());
    s->value_count = 0;
    while (true) {
      const Token t = lex_.next();
      if (t.is(";"))
        return true;
      ValueDescription v;
      if (t.kind != TokenKind::kWord || !parse_integer(t.text, v.value))
        return fail_at(t, "expected an integer value or ';' in VAL_");
      const Token text = lex_.next();
      if (text.kind != TokenKind::kString)
        return fail_at(text, "expected the value's text string");
      if (!v.text.assign(text.text))
        return fail_at(text, "value text longer than kMaxValueTextLength (" +
                                 std::to_string(kMaxValueTextLength) + ")");
      if (values_.size() >= kMaxValueDescriptions)
        return fail_at(t, "more value descriptions than kMaxValueDescriptions (" +
                              std::to_string(kMaxValueDescriptions) + ")");
      values_.push_back(v);
      ++s->value_count;
    }
  }

  // SG_MUL_VAL_ id signal multiplexor a-b, c-d ;  (extended multiplexing, one level)
  bool mux_values(const Token& start) {
    Token id_token;
    Token name;
    Token mux_name;
    if (!word(id_token, "a message id") || !word(name, "a signal name") ||
        !word(mux_name, "the multiplexor name"))
      return false;
    DbcSignal* s = nullptr;
    if (!lookup_signal(id_token, name, s))
      return false;
    const DbcMessage& m = messages_[s->message];
    if (s->mux != MuxRole::kMultiplexed || m.multiplexor == kNoIndex ||
        signals_[m.first_signal + m.multiplexor].name.view() != mux_name.text)
      return fail_at(start, "SG_MUL_VAL_ for " + quoted(name.text) +
                                " does not match its message's multiplexor");
    s->mux_range_count = 0;
    while (true) {
      const Token t = lex_.next();
      if (t.is(";"))
        return true;
      if (t.is(","))
        continue;
      const std::size_t dash = t.text.find('-');
      MuxRange r;
      if (t.kind != TokenKind::kWord || dash == std::string_view::npos ||
          !parse_integer(t.text.substr(0, dash), r.low) ||
          !parse_integer(t.text.substr(dash + 1), r.high) || r.low > r.high)
        return fail_at(t, "expected a range such as 8-8 in SG_MUL_VAL_");
      if (s->mux_range_count >= kMaxMuxRanges)
        return fail_at(t, "more SG_MUL_VAL_ ranges than kMaxMuxRanges (" +
                              std::to_string(kMaxMuxRanges) + ")");
      s->mux_ranges[s->mux_range_count++] = r;
    }
  }

  // SIG_VALTYPE_ id signal : 1 ;  Floating-point signals would decode wrongly as integers.
  bool value_type(const Token& start) {
    Token id_token;
    Token name;
    unsigned type = 0;
    if (!word(id_token, "a message id") || !word(name, "a signal name"))
      return false;
    if (lex_.peek().is(":"))
      lex_.next();
    if (!integer(type, "the value type"))
      return false;
    if (type != 0)
      return fail_at(start, "signal " + quoted(name.text) +
                                " is floating point (SIG_VALTYPE_); only integer signals are "
                                "supported");
    return expect(";", "after SIG_VALTYPE_");
  }

  // Moves what was parsed into the Dbc's tables, each allocated once at its final size.
  bool finish() {
    const std::size_t n = messages_.size();
    std::vector<std::uint16_t> by_id(n);
    for (std::size_t i = 0; i < n; ++i)
      by_id[i] = static_cast<std::uint16_t>(i);
    auto key = [this](std::uint16_t i) {
      const DbcMessage& m = messages_[i];
      return (m.extended ? (1ull << 32) : 0ull) | m.id;
    };
    std::sort(by_id.begin(), by_id.end(),
              [&](std::uint16_t a, std::uint16_t b) { return key(a) < key(b); });
    dbc_.messages_.assign(messages_);
    dbc_.signals_.assign(signals_);
    dbc_.values_.assign(values_);
    dbc_.by_id_.assign(by_id);
    return true;
  }

  Dbc& dbc_;
  Lexer lex_;
  const std::string& source_;
  rcs::ConfigError& error_;
  bool in_message_ = false;
  bool skip_message_ = false;
  Token message_token_;
  // Grown while parsing (start-up), then copied into the Dbc by finish().
  std::vector<DbcMessage> messages_;
  std::vector<DbcSignal> signals_;
  std::vector<ValueDescription> values_;
};

void Dbc::clear() {
  messages_.clear();
  signals_.clear();
  values_.clear();
  nodes_.clear();
  by_id_.clear();
}

bool Dbc::parse(std::string_view text, const std::string& source_name, rcs::ConfigError& error) {
  clear();
  source_name_ = source_name;
  DbcParser parser(*this, text, source_name_, error);
  if (!parser.run()) {
    clear();
    return false;
  }
  return true;
}

bool Dbc::load_file(const std::string& path, rcs::ConfigError& error) {
  // As every start-up file: opened without blocking (a FIFO cannot hang start-up), anything but a
  // regular file refused, and the size checked before a byte is read.
  std::string text;
  if (!rcs::read_small_file(path, kMaxDbcFileBytes, "a DBC file", text, error))
    return false;
  return parse(text, path, error);
}

const DbcMessage* Dbc::find_message(std::uint32_t id, bool extended) const {
  const std::uint64_t wanted = (extended ? (1ull << 32) : 0ull) | id;
  std::size_t low = 0;
  std::size_t high = messages_.size();
  while (low < high) {
    const std::size_t mid = low + (high - low) / 2;
    const DbcMessage& m = messages_[by_id_[mid]];
    const std::uint64_t key = (m.extended ? (1ull << 32) : 0ull) | m.id;
    if (key == wanted)
      return &m;
    if (key < wanted)
      low = mid + 1;
    else
      high = mid;
  }
  return nullptr;
}

const DbcMessage* Dbc::find_message(std::string_view name) const {
  for (const DbcMessage& m : messages_)
    if (m.name.view() == name)
      return &m;
  return nullptr;
}

std::uint16_t Dbc::find_signal(const DbcMessage& message, std::string_view name) const {
  for (std::uint16_t i = 0; i < message.signal_count; ++i)
    if (signals_[message.first_signal + i].name.view() == name)
      return i;
  return kNoIndex;
}

std::string_view Dbc::value_text(const DbcSignal& signal, std::int64_t raw) const {
  for (const ValueDescription& v : values_of(signal))
    if (v.value == raw)
      return v.text.view();
  return {};
}

}  // namespace traverse::drivers::vehicle
