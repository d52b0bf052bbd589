#include "server/api/prometheus_text.hpp"

#include <charconv>
#include <cmath>

namespace bead::server {

std::string PrometheusText::escape_label(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string PrometheusText::seconds_text(std::int64_t ns) {
  std::string out = ns < 0 ? "-" : "";
  const std::uint64_t n =
      ns < 0 ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  out += std::to_string(n / 1'000'000'000);
  std::string fraction = std::to_string(n % 1'000'000'000);
  fraction.insert(0, 9 - fraction.size(), '0');
  while (!fraction.empty() && fraction.back() == '0') fraction.pop_back();
  if (!fraction.empty()) out += "." + fraction;
  return out;
}

void PrometheusText::family(std::string_view name, std::string_view type, std::string_view help) {
  text_ += "# HELP ";
  text_ += name;
  text_ += ' ';
  for (const char c : help) text_ += c == '\n' ? ' ' : c;
  text_ += "\n# TYPE ";
  text_ += name;
  text_ += ' ';
  text_ += type;
  text_ += '\n';
}

void PrometheusText::line(std::string_view name, const Labels& labels, std::string_view value) {
  text_ += name;
  if (!labels.empty()) {
    text_ += '{';
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (i > 0) text_ += ',';
      text_ += labels[i].first;
      text_ += "=\"";
      text_ += escape_label(labels[i].second);
      text_ += '"';
    }
    text_ += '}';
  }
  text_ += ' ';
  text_ += value;
  text_ += '\n';
}

void PrometheusText::sample(std::string_view name, const Labels& labels, double value) {
  if (std::isnan(value)) return line(name, labels, "NaN");
  if (std::isinf(value)) return line(name, labels, value > 0 ? "+Inf" : "-Inf");
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  line(name, labels, std::string_view(buffer, static_cast<std::size_t>(end - buffer)));
}

void PrometheusText::sample(std::string_view name, const Labels& labels, std::uint64_t value) {
  line(name, labels, std::to_string(value));
}

void PrometheusText::histogram(std::string_view name, const Labels& labels,
                               const engine::LatencyHistogram::Snapshot& h) {
  const std::string base(name);
  std::uint64_t total = 0;
  for (const auto c : h.counts) total += c;
  const auto& bounds = engine::LatencyHistogram::bounds_ns();
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    cumulative += h.counts[i];
    Labels with = labels;
    with.emplace_back("le", seconds_text(bounds[i]));
    sample(base + "_bucket", with, cumulative);
  }
  Labels inf = labels;
  inf.emplace_back("le", "+Inf");
  sample(base + "_bucket", inf, total);
  sample(base + "_sum", labels, static_cast<double>(h.sum_ns) / 1e9);
  sample(base + "_count", labels, total);
}

void PrometheusText::duration_summary(std::string_view name, const Labels& labels,
                                      const engine::LatencyHistogram::Snapshot& h) {
  const std::string base(name);
  for (const auto& [q, text] : {std::pair{0.5, "0.5"}, std::pair{0.99, "0.99"}}) {
    Labels with = labels;
    with.emplace_back("quantile", text);
    sample(base, with, static_cast<double>(h.quantile_ns(q)) / 1e9);
  }
  Labels max = labels;
  max.emplace_back("quantile", "1");
  sample(base, max, static_cast<double>(h.max_ns) / 1e9);
  std::uint64_t total = 0;
  for (const auto c : h.counts) total += c;
  sample(base + "_sum", labels, static_cast<double>(h.sum_ns) / 1e9);
  sample(base + "_count", labels, total);
}

}  // namespace bead::server
