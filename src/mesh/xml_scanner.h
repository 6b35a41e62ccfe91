// A small, tolerant XML reader for the VTK XML formats: elements, attributes and the byte range of each
// element's content, with line numbers for messages. No DTDs, namespaces or entity definitions — VTK
// files use none — but declarations, comments, CDATA and DOCTYPE are skipped. The five predefined
// entities and numeric character references are decoded in attribute values.
//
// One element can be declared "raw" (VTK's AppendedData): its content is binary, so parsing stops at its
// start tag; the element is kept with its content running to the end of the data.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tetscan {

struct XmlElement {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::vector<XmlElement> children;
    size_t offset = 0;       // byte of the '<' of the start tag
    long long line = 1;      // line of that '<'
    size_t contentBegin = 0; // first byte after the start tag
    size_t contentEnd = 0;   // the '<' of the end tag (contentBegin for an empty element)
    long long contentLine = 1;

    const std::string *attribute(std::string_view key) const;
    // The first child named `childName`, or nullptr.
    const XmlElement *child(std::string_view childName) const;
};

// Parses `data`; the returned element is a synthetic document root whose children are the top-level
// elements. Throws InputError (file, line) on malformed markup. `rawElement` (may be empty) names the
// element whose content is not XML.
XmlElement parseXml(std::string_view data, const std::string &file, std::string_view rawElement);

} // namespace tetscan
