#include "mesh/xml_scanner.h"

#include "core/error.h"

#include <algorithm>
#include <cstring>

namespace tetscan {

const std::string *XmlElement::attribute(std::string_view key) const {
    for (const auto &a : attributes)
        if (a.first == key) return &a.second;
    return nullptr;
}

const XmlElement *XmlElement::child(std::string_view childName) const {
    for (const XmlElement &c : children)
        if (c.name == childName) return &c;
    return nullptr;
}

namespace {

// Deeper nesting than any VTK file has (VTKFile/UnstructuredGrid/Piece/PointData/DataArray/InformationKey
// is 6); the bound keeps a hostile file from growing the element stack without limit.
constexpr size_t kMaxDepth = 64;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool isNameChar(char c) { return !isSpace(c) && c != '=' && c != '>' && c != '/' && c != '<' && c != '"' && c != '\''; }

void appendUtf8(std::string &out, unsigned long cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

std::string decodeEntities(std::string_view v) {
    if (v.find('&') == std::string_view::npos) return std::string(v);
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) {
        if (v[i] != '&') {
            out += v[i];
            continue;
        }
        size_t semi = v.find(';', i);
        if (semi == std::string_view::npos || semi - i > 10) {
            out += v[i]; // tolerant: a bare '&' stays as it is
            continue;
        }
        std::string_view ent = v.substr(i + 1, semi - i - 1);
        if (ent == "lt") out += '<';
        else if (ent == "gt") out += '>';
        else if (ent == "amp") out += '&';
        else if (ent == "quot") out += '"';
        else if (ent == "apos") out += '\'';
        else if (!ent.empty() && ent[0] == '#') {
            unsigned long cp = std::strtoul(std::string(ent.substr(ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X') ? 2 : 1)).c_str(),
                                            nullptr, ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X') ? 16 : 10);
            appendUtf8(out, std::min<unsigned long>(cp, 0x10FFFF));
        } else {
            out += v.substr(i, semi - i + 1);
        }
        i = semi;
    }
    return out;
}

class XmlParser {
  public:
    XmlParser(std::string_view data, const std::string &file, std::string_view raw)
        : data_(data), file_(file), raw_(raw) {}

    XmlElement parse() {
        if (data_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
        std::vector<XmlElement> stack(1);
        stack[0].name = "#document";
        while (pos_ < data_.size()) {
            size_t lt = data_.find('<', pos_);
            if (lt == std::string_view::npos) lt = data_.size();
            advanceTo(lt);
            if (pos_ >= data_.size()) break;
            std::string_view rest = data_.substr(pos_);
            if (rest.substr(0, 4) == "<!--") {
                skipPast("-->", "comment");
            } else if (rest.substr(0, 9) == "<![CDATA[") {
                skipPast("]]>", "CDATA section");
            } else if (rest.substr(0, 2) == "<?") {
                skipPast("?>", "processing instruction");
            } else if (rest.substr(0, 2) == "<!") {
                skipPast(">", "declaration");
            } else if (rest.substr(0, 2) == "</") {
                closeElement(stack);
            } else if (openElement(stack)) {
                break; // the raw element: the rest is not XML
            }
        }
        if (stack.size() > 1 && !stoppedAtRaw_)
            fail(stack.back().line, "unexpected end of file: <" + stack.back().name + "> is not closed");
        while (stack.size() > 1) {
            XmlElement e = std::move(stack.back());
            stack.pop_back();
            if (e.contentEnd < e.contentBegin) e.contentEnd = data_.size();
            stack.back().children.push_back(std::move(e));
        }
        return std::move(stack[0]);
    }

  private:
    [[noreturn]] void fail(long long line, const std::string &what) const { throw InputError(file_, lineWhere(line), what); }

    void advanceTo(size_t target) {
        line_ += std::count(data_.begin() + std::ptrdiff_t(pos_), data_.begin() + std::ptrdiff_t(target), '\n');
        pos_ = target;
    }
    void skipPast(std::string_view end, const char *what) {
        size_t at = data_.find(end, pos_);
        if (at == std::string_view::npos) fail(line_, std::string("unexpected end of file inside a ") + what);
        advanceTo(at + end.size());
    }
    void skipSpace() {
        size_t p = pos_;
        while (p < data_.size() && isSpace(data_[p])) ++p;
        advanceTo(p);
    }
    std::string_view readName() {
        size_t start = pos_;
        while (pos_ < data_.size() && isNameChar(data_[pos_])) ++pos_;
        return data_.substr(start, pos_ - start);
    }

    void closeElement(std::vector<XmlElement> &stack) {
        long long line = line_;
        size_t lt = pos_;
        pos_ += 2;
        std::string_view name = readName();
        skipSpace();
        if (pos_ >= data_.size() || data_[pos_] != '>') fail(line, "malformed end tag </" + std::string(name) + ">");
        ++pos_;
        if (stack.size() == 1) fail(line, "end tag </" + std::string(name) + "> without a start tag");
        if (stack.back().name != name)
            fail(line, "end tag </" + std::string(name) + "> does not match <" + stack.back().name + "> (line " +
                           std::to_string(stack.back().line) + ")");
        XmlElement e = std::move(stack.back());
        stack.pop_back();
        e.contentEnd = lt;
        stack.back().children.push_back(std::move(e));
    }

    // Returns true when the element is the raw one (parsing stops).
    bool openElement(std::vector<XmlElement> &stack) {
        XmlElement e;
        e.offset = pos_;
        e.line = line_;
        ++pos_;
        e.name = std::string(readName());
        if (e.name.empty()) fail(e.line, "malformed start tag");
        bool selfClosing = false;
        for (;;) {
            skipSpace();
            if (pos_ >= data_.size()) fail(e.line, "unexpected end of file in the start tag <" + e.name + ">");
            char c = data_[pos_];
            if (c == '>') {
                ++pos_;
                break;
            }
            if (c == '/' && pos_ + 1 < data_.size() && data_[pos_ + 1] == '>') {
                pos_ += 2;
                selfClosing = true;
                break;
            }
            long long attrLine = line_;
            std::string_view key = readName();
            if (key.empty()) fail(attrLine, "unexpected character '" + std::string(1, c) + "' in <" + e.name + ">");
            skipSpace();
            if (pos_ >= data_.size() || data_[pos_] != '=')
                fail(attrLine, "attribute " + std::string(key) + " of <" + e.name + "> has no value");
            ++pos_;
            skipSpace();
            if (pos_ >= data_.size() || (data_[pos_] != '"' && data_[pos_] != '\''))
                fail(attrLine, "the value of attribute " + std::string(key) + " is not quoted");
            char quote = data_[pos_++];
            size_t end = data_.find(quote, pos_);
            if (end == std::string_view::npos) fail(attrLine, "unterminated value of attribute " + std::string(key));
            e.attributes.emplace_back(std::string(key), decodeEntities(data_.substr(pos_, end - pos_)));
            advanceTo(end + 1);
        }
        e.contentBegin = e.contentEnd = pos_;
        e.contentLine = line_;
        if (selfClosing) {
            stack.back().children.push_back(std::move(e));
            return false;
        }
        if (!raw_.empty() && e.name == raw_) {
            e.contentEnd = data_.size();
            stack.push_back(std::move(e));
            stoppedAtRaw_ = true;
            return true;
        }
        if (stack.size() > kMaxDepth) fail(e.line, "elements nested deeper than " + std::to_string(kMaxDepth));
        e.contentEnd = 0; // set by the end tag
        stack.push_back(std::move(e));
        return false;
    }

    std::string_view data_;
    const std::string &file_;
    std::string_view raw_;
    size_t pos_ = 0;
    long long line_ = 1;
    bool stoppedAtRaw_ = false;
};

} // namespace

XmlElement parseXml(std::string_view data, const std::string &file, std::string_view rawElement) {
    return XmlParser(data, file, rawElement).parse();
}

} // namespace tetscan
