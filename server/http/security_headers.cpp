#include "server/http/security_headers.hpp"

#include <sodium.h>

#include <array>
#include <cstddef>

namespace bead::server {

namespace {

constexpr std::string_view kCsp = "Content-Security-Policy";
constexpr std::size_t npos = std::string_view::npos;

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
}

// `needle` is lower case.
std::size_t find_ci(std::string_view text, std::string_view needle, std::size_t from) {
  if (needle.size() > text.size()) return npos;
  for (std::size_t i = from; i + needle.size() <= text.size(); ++i) {
    std::size_t k = 0;
    while (k < needle.size() && lower(text[i + k]) == needle[k]) ++k;
    if (k == needle.size()) return i;
  }
  return npos;
}

bool equals_ci(std::string_view a, std::string_view lower_b) {
  if (a.size() != lower_b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (lower(a[i]) != lower_b[i]) return false;
  }
  return true;
}

// The '>' that ends a start tag whose attributes begin at `from` (quoted values may hold '>').
std::size_t end_of_tag(std::string_view html, std::size_t from) {
  char quote = 0;
  for (std::size_t i = from; i < html.size(); ++i) {
    const char c = html[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '>') {
      return i;
    }
  }
  return npos;
}

// Whether the attributes of a start tag (the text between the tag's name and its '>') name
// `lower_name`.
bool has_attribute(std::string_view attributes, std::string_view lower_name) {
  std::size_t i = 0;
  while (i < attributes.size()) {
    while (i < attributes.size() && (is_space(attributes[i]) || attributes[i] == '/')) ++i;
    const std::size_t name_start = i;
    while (i < attributes.size() && !is_space(attributes[i]) && attributes[i] != '=' &&
           attributes[i] != '/')
      ++i;
    if (equals_ci(attributes.substr(name_start, i - name_start), lower_name)) return true;
    while (i < attributes.size() && is_space(attributes[i])) ++i;
    if (i < attributes.size() && attributes[i] == '=') {
      ++i;
      while (i < attributes.size() && is_space(attributes[i])) ++i;
      if (i < attributes.size() && (attributes[i] == '"' || attributes[i] == '\'')) {
        const char quote = attributes[i++];
        while (i < attributes.size() && attributes[i] != quote) ++i;
        ++i;
      } else {
        while (i < attributes.size() && !is_space(attributes[i])) ++i;
      }
    }
  }
  return false;
}

std::string normalise_newlines(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      out += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

// "text/html; charset=utf-8" and the like: a page a browser may render and run scripts in.
bool is_document(std::string_view content_type) {
  const auto semicolon = content_type.find(';');
  std::string_view type = content_type.substr(0, semicolon);
  while (!type.empty() && is_space(type.back())) type.remove_suffix(1);
  while (!type.empty() && is_space(type.front())) type.remove_prefix(1);
  return equals_ci(type, "text/html") || equals_ci(type, "application/xhtml+xml") ||
         equals_ci(type, "image/svg+xml");
}

}  // namespace

std::vector<std::string> inline_scripts(std::string_view html) {
  constexpr std::string_view kOpen = "<script";
  constexpr std::string_view kClose = "</script";
  std::vector<std::string> scripts;
  std::size_t at = 0;
  while ((at = find_ci(html, kOpen, at)) != npos) {
    const std::size_t name_end = at + kOpen.size();
    if (name_end >= html.size()) break;
    if (!is_space(html[name_end]) && html[name_end] != '>' && html[name_end] != '/') {
      at = name_end;  // <scripts>, <script-x>: another element
      continue;
    }
    const std::size_t tag_end = end_of_tag(html, name_end);
    if (tag_end == npos) break;
    const std::size_t close = find_ci(html, kClose, tag_end + 1);
    if (close == npos) break;
    if (!has_attribute(html.substr(name_end, tag_end - name_end), "src")) {
      scripts.push_back(normalise_newlines(html.substr(tag_end + 1, close - tag_end - 1)));
    }
    at = close + kClose.size();
  }
  return scripts;
}

std::string script_hash_source(std::string_view script) {
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(script.data()),
                     script.size());
  constexpr int kVariant = sodium_base64_VARIANT_ORIGINAL;
  std::array<char, sodium_base64_ENCODED_LEN(crypto_hash_sha256_BYTES, kVariant)> base64{};
  sodium_bin2base64(base64.data(), base64.size(), digest.data(), digest.size(), kVariant);
  return "'sha256-" + std::string{base64.data()} + "'";
}

std::string page_policy(std::string_view html) {
  std::string scripts = "script-src 'self'";
  for (const auto& script : inline_scripts(html)) scripts += " " + script_hash_source(script);
  return "default-src 'self'; " + scripts +
         "; img-src 'self' data:; object-src 'none'; base-uri 'none'; form-action 'self'; "
         "frame-ancestors 'none'";
}

void add_security_headers(http::response_header<>& fields, bool tls) {
  fields.set("X-Content-Type-Options", "nosniff");
  // Nothing to other sites; "no-referrer" would also strip the server's own requests' Referer
  // (and make a plain form POST send "Origin: null") for no gain.
  fields.set("Referrer-Policy", "same-origin");
  if (tls) fields.set("Strict-Transport-Security", "max-age=31536000");
  if (fields.find(kCsp) == fields.end() && is_document(fields[http::field::content_type])) {
    fields.set(kCsp, kDocumentPolicy);
  }
}

}  // namespace bead::server
