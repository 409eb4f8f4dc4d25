// The HTML report (diff_report.h): a section per run (a suite's test), the worst frames
// first (by verdict, then by how far past its limit), each with what failed, A, B (a
// button flips A to B in place), the heat map of the colour difference (rings mark NaN
// and infinities) and the alpha difference, the metrics of the text report, and for
// sequences an SVG plot of the error over the frames.
// Opened with #selftest the page checks itself and writes what it found into the DOM
// (tests/cli/report_test.sh reads it with a headless browser).
#include "cli/diff_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>

#include "cli/markup.h"
#include "spindle/error.h"
#include "spindle/support/atomic_file.h"

namespace spindle::cli {

namespace {

constexpr const char* kManifest = ".spindle-report";

std::string html(const std::string& s) { return escapeMarkup(s); }

std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string verdictClass(DiffVerdict v) {
  switch (v) {
    case DiffVerdict::Pass: return "pass";
    case DiffVerdict::Warn: return "warn";
    default: return "fail";
  }
}

std::string entryTitle(const DiffEntry& e) { return e.frame == kNoFrame ? std::string("Images") : "Frame " + std::to_string(e.frame); }
/// The card's id: unique over the page (`section` numbers a suite's tests).
std::string entryId(const DiffEntry& e, const std::string& section) {
  return section + (e.frame == kNoFrame ? std::string("image") : "frame-" + std::to_string(e.frame));
}
bool compared(const DiffReport& r) { return r.verdict != DiffVerdict::Mismatch && r.verdict != DiffVerdict::Unreadable && r.pixels > 0; }

const char* kStyle = R"(
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; background: #1e1f22; color: #ddd; }
h1 { font-size: 20px; margin: 0 0 .3em; } h2 { font-size: 16px; margin: 0 0 .5em; }
a { color: #8cf; } code { color: #eee; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 3px; font-weight: 600; color: #111; }
.badge.pass { background: #6c6; } .badge.warn { background: #eb5; } .badge.fail { background: #e66; }
.card { background: #2b2d31; border-left: 6px solid #6c6; margin: 1em 0; padding: .8em 1em; border-radius: 4px; }
.card.warn { border-color: #eb5; } .card.fail { border-color: #e66; }
.panels { display: flex; flex-wrap: wrap; gap: 10px; }
figure { margin: 0; flex: 0 0 420px; max-width: 420px; } figcaption { font-size: 12px; color: #aaa; }
figure img { display: block; width: 100%; height: auto; image-rendering: pixelated; background:
  repeating-conic-gradient(#555 0 25%, #444 0 50%) 0 0 / 16px 16px; }
table.metrics { border-collapse: collapse; margin: .5em 0; font-size: 13px; }
table.metrics td { padding: 1px 10px 1px 0; } table.metrics td:first-child { color: #aaa; }
.controls { margin: .8em 0; } .hidden { display: none; }
button { background: #444; color: #eee; border: 1px solid #666; border-radius: 3px; padding: 2px 10px; cursor: pointer; }
#plot svg { background: #26272b; }
.note { color: #eb5; } .why { color: #f99; font-weight: 600; } .why.warn { color: #eb5; }
h2.test { font-size: 18px; margin-top: 1.5em; border-bottom: 1px solid #444; }
)";

// The page's own code: flipping A and B, the failed-only view, and the self-test.
const char* kScript = R"(
function flip(id) {
  const img = document.getElementById(id + '-ab'), label = document.getElementById(id + '-ablabel');
  const toB = img.dataset.shown !== 'b';
  img.src = toB ? img.dataset.b : img.dataset.a;
  img.dataset.shown = toB ? 'b' : 'a';
  label.textContent = toB ? 'B' : 'A';
}
function failedOnly(on) {
  for (const card of document.querySelectorAll('.card'))
    card.classList.toggle('hidden', on && card.classList.contains('pass'));
}
function selfTest() {
  const out = [];
  let ok = true;
  const imgs = [...document.querySelectorAll('img')];
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0));
  out.push('images: ' + (imgs.length - broken.length) + ' loaded, ' + broken.length + ' broken');
  ok = ok && broken.length === 0;
  const first = document.querySelector('img.ab');
  if (first) {
    const id = first.id.replace(/-ab$/, ''), a = first.getAttribute('src');
    flip(id);
    const flipped = first.getAttribute('src') === first.dataset.b && document.getElementById(id + '-ablabel').textContent === 'B';
    flip(id);
    const back = first.getAttribute('src') === a;
    out.push('toggle: ' + (flipped && back && first.dataset.a !== first.dataset.b ? 'ok' : 'broken'));
    ok = ok && flipped && back;
  } else out.push('toggle: none');
  const cards = [...document.querySelectorAll('.card')];
  const failed = cards.filter(c => c.classList.contains('fail'));
  out.push('cards: ' + cards.length + ', marked failed: ' + failed.map(c => c.id).join(' '));
  failedOnly(true);
  const shown = cards.filter(c => !c.classList.contains('hidden')).length;
  failedOnly(false);
  const passing = cards.filter(c => c.classList.contains('pass')).length;
  out.push('failed-only view: ' + shown + ' of ' + cards.length + ' shown');
  ok = ok && shown === cards.length - passing;
  out.push('SELFTEST ' + (ok ? 'PASS' : 'FAIL'));
  document.getElementById('selftest').textContent = out.join('\n');
}
window.addEventListener('load', () => { if (location.hash === '#selftest') selfTest(); });
)";

/// The error over the frames: mean, 95th percentile and max per frame, log scale.
std::string plot(const DiffRun& run, const std::string& section) {
  const double W = 760, H = 220, left = 56, right = 12, top = 12, bottom = 34;
  double hi = 1e-6;  // the largest finite error sets the scale; infinite ones are drawn at the top
  for (const auto& e : run.entries)
    if (std::isfinite(e.report.maxError)) hi = std::max(hi, e.report.maxError);
  const double lo = 1e-7, top10 = std::pow(10, std::ceil(std::log10(hi)));
  auto yOf = [&](double v) {
    const double l = std::log10(std::clamp(std::isnan(v) ? lo : v, lo, top10));
    return top + (H - top - bottom) * (1 - (l - std::log10(lo)) / (std::log10(top10) - std::log10(lo)));
  };
  const size_t n = run.entries.size();
  auto xOf = [&](size_t i) { return left + (W - left - right) * (n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.5); };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H) + "\" role=\"img\" aria-label=\"error over the frames\">";
  for (double d = std::log10(lo); d <= std::log10(top10) + 1e-9; d += 1) {
    const double y = yOf(std::pow(10, d));
    s += "<line x1=\"" + num(left) + "\" x2=\"" + num(W - right) + "\" y1=\"" + num(y) + "\" y2=\"" + num(y) + "\" stroke=\"#3a3b40\"/>";
    s += "<text x=\"" + num(left - 6) + "\" y=\"" + num(y + 4) + "\" fill=\"#999\" font-size=\"11\" text-anchor=\"end\">1e" + std::to_string(static_cast<int>(std::lround(d))) + "</text>";
  }
  if (run.options.perPixelFail) {  // (the line of a criterion that is on)
    const double fy = yOf(run.options.fail);
    s += "<line x1=\"" + num(left) + "\" x2=\"" + num(W - right) + "\" y1=\"" + num(fy) + "\" y2=\"" + num(fy) + "\" stroke=\"#e66\" stroke-dasharray=\"4 3\"/>";
    s += "<text x=\"" + num(W - right) + "\" y=\"" + num(fy - 3) + "\" fill=\"#e66\" font-size=\"11\" text-anchor=\"end\">--fail " + num(run.options.fail) + "</text>";
  }
  const char* colours[3] = {"#8cf", "#c9f", "#fc6"};
  for (int k = 0; k < 3; ++k) {
    std::string pts;
    for (size_t i = 0; i < n; ++i) {
      const DiffReport& r = run.entries[i].report;
      if (!compared(r)) continue;
      const double v = k == 0 ? r.meanError : k == 1 ? r.p95Error : r.maxError;
      pts += num(xOf(i)) + "," + num(yOf(v)) + " ";
    }
    s += "<polyline fill=\"none\" stroke=\"" + std::string(colours[k]) + "\" stroke-width=\"1.5\" points=\"" + pts + "\"/>";
  }
  for (size_t i = 0; i < n; ++i) {
    const DiffEntry& e = run.entries[i];
    const std::string c = verdictClass(e.report.verdict);
    // Frames that were not compared (unreadable, mismatched) sit at the top, as squares.
    const bool wasCompared = compared(e.report);
    const double y = wasCompared ? yOf(e.report.maxError) : top;
    const std::string fill = c == "pass" ? "#6c6" : c == "warn" ? "#eb5" : "#e66";
    const std::string title = "<title>frame " + std::to_string(e.frame) + ": " + verdictName(e.report.verdict) +
                              (wasCompared ? ", max " + num(e.report.maxError) : ": " + html(e.report.message)) + "</title>";
    s += "<a href=\"#" + entryId(e, section) + "\">" +
         (wasCompared ? "<circle cx=\"" + num(xOf(i)) + "\" cy=\"" + num(y) + "\" r=\"4\" fill=\"" + fill + "\">" + title + "</circle>"
                   : "<rect x=\"" + num(xOf(i) - 4) + "\" y=\"" + num(y - 4) + "\" width=\"8\" height=\"8\" fill=\"" + fill + "\">" + title + "</rect>") +
         "</a>";
    if (n <= 24 || i % ((n + 23) / 24) == 0)
      s += "<text x=\"" + num(xOf(i)) + "\" y=\"" + num(H - bottom + 16) + "\" fill=\"#999\" font-size=\"11\" text-anchor=\"middle\">" +
           std::to_string(e.frame) + "</text>";
  }
  s += "<text x=\"" + num(left) + "\" y=\"" + num(H - 4) + "\" fill=\"#8cf\" font-size=\"11\">mean</text>"
       "<text x=\"" + num(left + 50) + "\" y=\"" + num(H - 4) + "\" fill=\"#c9f\" font-size=\"11\">95th percentile</text>"
       "<text x=\"" + num(left + 160) + "\" y=\"" + num(H - 4) + "\" fill=\"#fc6\" font-size=\"11\">max (dots: verdict)</text>";
  return s + "</svg>";
}

/// The heat map's scale (image_diff.h, heatLevel), as the module draws it.
std::string legend() {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"340\" height=\"34\"><defs><linearGradient id=\"heat\">"
                  "<stop offset=\"0\" stop-color=\"#3b0d73\"/><stop offset=\"0.375\" stop-color=\"#bf1a59\"/>"
                  "<stop offset=\"0.625\" stop-color=\"#fa730d\"/><stop offset=\"0.875\" stop-color=\"#fce633\"/>"
                  "<stop offset=\"1\" stop-color=\"#ffffff\"/></linearGradient></defs>"
                  "<rect x=\"10\" y=\"2\" width=\"16\" height=\"14\" fill=\"#000\" stroke=\"#666\"/>"
                  "<text x=\"18\" y=\"30\" fill=\"#999\" font-size=\"10\" text-anchor=\"middle\">0</text>"
                  "<rect x=\"40\" y=\"2\" width=\"280\" height=\"14\" fill=\"url(#heat)\"/>";
  for (int k = 0; k <= 4; ++k)
    s += "<text x=\"" + std::to_string(40 + 70 * k) + "\" y=\"30\" fill=\"#999\" font-size=\"10\" text-anchor=\"middle\">" +
         (k == 4 ? std::string("\xe2\x89\xa5 1") : "1e-" + std::to_string(4 - k)) + "</text>";
  return s + "</svg>";
}

std::string metricsTable(const DiffEntry& e, const DiffOptions& o) {
  const DiffReport& r = e.report;
  auto row = [](const std::string& k, const std::string& v) { return "<tr><td>" + k + "</td><td>" + v + "</td></tr>"; };
  std::string s = "<table class=\"metrics\">";
  s += row("A", "<code>" + html(e.a) + "</code>") + row("B", "<code>" + html(e.b) + "</code>");
  if (!compared(r)) return s + row("why", html(r.message)) + "</table>";
  std::string channels;
  for (const auto& c : r.channels) channels += (channels.empty() ? "" : ", ") + c;
  const double n = static_cast<double>(r.pixels);
  s += row("channels", html(channels) + " (" + std::to_string(r.width) + "x" + std::to_string(r.height) + ")");
  s += row("mean / RMS error", num(r.meanError) + " / " + num(r.rmsError));
  s += row("peak SNR", num(r.psnr) + " dB");
  s += row("95th percentile", num(r.p95Error));
  std::string va, vb;
  for (size_t i = 0; i < r.maxValuesA.size(); ++i) va += (i ? ", " : "") + num(r.maxValuesA[i]), vb += (i ? ", " : "") + num(r.maxValuesB[i]);
  s += row("max error", r.maxError > 0 ? num(r.maxError) + " at (" + std::to_string(r.maxX) + ", " + std::to_string(r.maxY) + ", " +
                                             html(r.maxChannel) + "): " + va + " vs " + vb
                                       : std::string("0: identical"));
  if (r.hasColour) s += row("colour (RGB) mean / max", num(r.colourMeanError) + " / " + num(r.colourMaxError));
  if (r.hasAlpha) s += row("alpha (A) mean / max", num(r.alphaMeanError) + " / " + num(r.alphaMaxError));
  const std::string off = " <span class=\"note\">(not a criterion here)</span>";
  s += row("over --warn " + num(o.warn), std::to_string(r.warnPixels) + " pixels (" + num(100 * static_cast<double>(r.warnPixels) / n) + "%)" +
                                             (o.perPixelWarn ? "" : off));
  s += row("over --fail " + num(o.fail), std::to_string(r.failPixels) + " pixels (" + num(100 * static_cast<double>(r.failPixels) / n) + "%)" +
                                             (o.perPixelFail ? "" : off));
  if (o.perceptual) s += row("perceptual test", std::to_string(r.perceptualFailures) + " pixels failed");
  if (r.imageMeasured)
    s += row("image (colour" + (o.downsample > 1 ? ", " + std::to_string(o.downsample) + "&times;" + std::to_string(o.downsample) + " means" : o.blur > 0 ? ", blur " + num(o.blur) : std::string()) + ")",
             "mean " + num(r.imageMeanError) + ", RMS " + num(r.imageRmsError) + ", PSNR " + num(r.imagePsnr) + " dB, bias " + num(100 * r.imageBias) + "%");
  if (r.ztestMade)
    s += row("z-test (alpha " + num(o.ztest) + ")", "bias " + num(r.ztestBias) + " (p " + num(r.ztestBiasP) + "), " + std::to_string(r.ztestOutliers) +
                                                     " outliers of " + std::to_string(r.ztestValues) + " values (level " + num(r.ztestOutlierLevel) + ")");
  auto place = [](const DiffReport::Place& p) {
    return " (first at (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + html(p.channel) + "))";
  };
  if (r.nonFiniteMismatches)
    s += row("NaN / infinity", std::to_string(r.nonFiniteMismatches) + " values in one image only" + place(r.firstNonFiniteMismatch));
  if (r.infMatches) s += row("infinity", std::to_string(r.infMatches) + " values the same infinity in both: equal");
  if (r.nonFiniteMatches > r.infMatches)
    s += row("NaN", std::to_string(r.nonFiniteMatches - r.infMatches) + " values NaN in both" + place(r.firstNonFiniteMatch) +
                        (r.nanFailures ? ": a failure unless --nan-match covers their channel" : ": matched (--nan-match)"));
  if (!r.nonFiniteFailures.empty()) {
    std::string at;
    for (size_t i = 0; i < r.nonFiniteFailures.size() && i < 8; ++i)
      at += (i ? ", " : "") + std::string("(") + std::to_string(r.nonFiniteFailures[i].first) + ", " + std::to_string(r.nonFiniteFailures[i].second) + ")";
    s += row("failing NaN / inf at", at + (r.nonFiniteFailures.size() > 8 ? ", ..." : "") + " (ringed on the heat map)");
  }
  if (!r.conversion.empty()) s += row("note", "<span class=\"note\">" + html(r.conversion) + "</span>");
  return s + "</table>";
}

std::string card(const DiffEntry& e, const DiffOptions& o, const std::string& section) {
  const std::string id = entryId(e, section), c = verdictClass(e.report.verdict);
  const DiffReport& r = e.report;
  std::string s = "<section class=\"card " + c + "\" id=\"" + id + "\"><h2>" + entryTitle(e) + " <span class=\"badge " + c + "\">" +
                  verdictName(r.verdict) + "</span></h2>";
  // What decided the verdict, first: the criterion, by how much.
  for (const DiffReport::Reason& why : r.reasons)
    s += "<p class=\"why" + std::string(r.verdict == DiffVerdict::Warn ? " warn" : "") + "\">" + html(reasonText(why)) + "</p>";
  s += metricsTable(e, o);
  if (compared(r) && r.reportImagesError.empty() && !e.images.empty()) {
    const std::string p = html(e.images);
    // Many frames: the page shows the downsized images; each links to its full size.
    auto shown = [&](const std::string& name) { return p + name + (e.thumbnails ? "_small.jpg" : ".png"); };
    auto full = [&](const std::string& name) { return p + name + ".png"; };
    auto link = [&](const std::string& name, const std::string& img) {
      return e.thumbnails ? "<a href=\"" + full(name) + "\">" + img + "</a>" : img;
    };
    s += "<div class=\"panels\">";
    s += "<figure><img class=\"ab\" id=\"" + id + "-ab\" src=\"" + shown("a") + "\" data-a=\"" + shown("a") + "\" data-b=\"" + shown("b") +
         "\" data-shown=\"a\" alt=\"A or B\" loading=\"lazy\" onclick=\"flip('" + id + "')\"><figcaption><button onclick=\"flip('" + id +
         "')\">flip A/B</button> showing <b id=\"" + id + "-ablabel\">A</b> (click the image to flip)" +
         (e.thumbnails ? " <a href=\"" + full("a") + "\">A</a>/<a href=\"" + full("b") + "\">B</a> at full size" : std::string()) +
         (r.hasColour ? std::string() : std::string("; the images' colour, for orientation")) + "</figcaption></figure>";
    s += "<figure>" + link("b", "<img src=\"" + shown("b") + "\" alt=\"B\" loading=\"lazy\">") + "<figcaption>B</figcaption></figure>";
    std::string comparedChannels;  // what the heat map shows (oiio_images.cpp, heatMap): colour, else all but alpha
    for (const auto& ch : r.channels)
      if (ch != "A" || r.channels.size() == 1) comparedChannels += (comparedChannels.empty() ? "" : ", ") + html(ch);
    s += "<figure>" + link("heat", "<img src=\"" + shown("heat") + "\" alt=\"difference\" loading=\"lazy\">") + "<figcaption>" +
         (r.hasColour ? std::string("colour difference, max |&Delta;| of R, G, B") : "difference, max |&Delta;| of " + comparedChannels) +
         " (scale above" + (r.nonFiniteFailures.empty() ? "" : "; cyan rings: NaN or infinity") + ")</figcaption></figure>";
    if (r.hasAlpha && r.alphaMaxError > 0)
      s += "<figure>" + link("alpha", "<img src=\"" + shown("alpha") + "\" alt=\"alpha difference\" loading=\"lazy\">") +
           "<figcaption>alpha difference |&Delta;A| (white = 1)</figcaption></figure>";
    else if (r.hasAlpha) s += "<figure><figcaption>alpha (A): identical</figcaption></figure>";
    s += "</div>";
  }
  return s + "</section>\n";
}

/// How far past its limit the deciding criterion is, for the order of the cards (worst first).
double severity(const DiffReport& r) {
  const DiffReport::Reason& why = r.reason;
  if (why.criterion.empty() || std::isnan(why.value)) return std::numeric_limits<double>::infinity();
  if (why.criterion == "min_psnr" || why.criterion == "warn_psnr") return why.limit - why.value;
  if (why.criterion == "ztest" || why.criterion == "ztest_outlier") return -std::log10(std::max(why.value, 1e-300));
  return why.limit > 0 ? why.value / why.limit : why.value;
}

std::string thresholdsText(const DiffOptions& o) {
  std::string s = "Thresholds (in the images' own values: linear light for EXR, code value / 255 for PNG): ";
  if (o.perPixelFail)
    s += "a value fails past " + num(o.fail) + (o.failRelative > 0 ? " and " + num(o.failRelative) + " relative" : std::string()) +
         ", an image when more than " + num(o.failPercent) + "% of its pixels fail" +
         (o.allowFailures ? " (" + std::to_string(o.allowFailures) + " failing pixels allowed)" : std::string()) + "; ";
  if (std::isfinite(o.hardFail)) s += "fails if any error passes " + num(o.hardFail) + "; ";
  if (o.perPixelWarn) s += "warnings past " + num(o.warn) + " on more than " + num(o.warnPercent) + "%; ";
  if (std::isfinite(o.hardWarn)) s += "warns if any error passes " + num(o.hardWarn) + "; ";
  const std::pair<const char*, double> image[] = {{"fail_mean", o.failMean}, {"warn_mean", o.warnMean}, {"fail_rms", o.failRms},
                                                  {"warn_rms", o.warnRms},   {"min_psnr", o.minPsnr},   {"warn_psnr", o.warnPsnr}};
  for (const auto& [key, v] : image)
    if (!std::isnan(v)) s += std::string(key) + " " + num(v) + "; ";
  if (o.downsample > 1) s += "image criteria after " + std::to_string(o.downsample) + "&times;" + std::to_string(o.downsample) + " means; ";
  if (o.blur > 0) s += "image criteria after a blur of " + num(o.blur) + "; ";
  if (o.ztest > 0) s += "z-test at alpha " + num(o.ztest) + "; ";
  if (s.size() >= 2 && s.compare(s.size() - 2, 2, "; ") == 0) s.resize(s.size() - 2);
  return s + ".";
}

std::string section(const DiffRun& run, size_t index, bool many) {
  const std::string prefix = many ? "t" + std::to_string(index) + "-" : "";
  std::string page;
  if (many) {
    const DiffVerdict worst = static_cast<DiffVerdict>(run.worst());
    page += "<h2 class=\"test\" id=\"test-" + std::to_string(index) + "\">" + html(run.name) + " <span class=\"badge " + verdictClass(worst) + "\">" +
            verdictName(worst) + "</span></h2>\n";
  }
  if (!run.error.empty()) page += "<p class=\"why\">" + html(run.error) + "</p>\n";
  page += "<p><code>" + html(run.a) + "</code> against <code>" + html(run.b) + "</code>";
  if (run.sequence()) page += run.frames == "found" ? std::string(", the frames on disk") : ", frames " + html(run.frames);
  page += "</p>\n<p class=\"summary\"" + std::string(many ? "" : " id=\"summary\"") + ">";
  const int pass = run.count(DiffVerdict::Pass), n = static_cast<int>(run.entries.size());
  if (n == 0) {
    page += run.error.empty() ? "No frames." : "Nothing compared: the test did not render.";
  } else if (pass == n) {
    bool identical = true;
    for (const auto& e : run.entries) identical &= e.report.maxError == 0 && e.report.nonFiniteMismatches == 0;
    page += identical ? (run.sequence() ? "All " + std::to_string(n) + " frames are identical." : std::string("The images are identical."))
                      : (run.sequence() ? "All " + std::to_string(n) + " frames pass." : std::string("The images pass."));
  } else {
    page += std::to_string(n - pass) + " of " + std::to_string(n) + (run.sequence() ? " frames" : " comparison") + " did not pass: " +
            std::to_string(run.count(DiffVerdict::Fail)) + " fail, " + std::to_string(run.count(DiffVerdict::Warn)) + " warn, " +
            std::to_string(run.count(DiffVerdict::Mismatch)) + " mismatch, " + std::to_string(run.count(DiffVerdict::Unreadable)) +
            " unreadable." + (run.sequence() ? " The worst come first." : "");
  }
  page += "</p>\n<p>" + thresholdsText(run.options) + "</p>\n";
  if (run.sequence() && !run.entries.empty()) page += "<div class=\"plot\"" + std::string(many ? "" : " id=\"plot\"") + ">" + plot(run, prefix) + "</div>\n";
  std::vector<const DiffEntry*> order;
  for (const auto& e : run.entries) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const DiffEntry* x, const DiffEntry* y) {
    if (x->report.verdict != y->report.verdict) return static_cast<int>(x->report.verdict) > static_cast<int>(y->report.verdict);
    return severity(x->report) > severity(y->report);
  });
  for (const DiffEntry* e : order) page += card(*e, run.options, prefix);
  return page;
}

}  // namespace

std::string prepareReportFolder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path d(dir), manifest = d / kManifest;
  if (fs::exists(d, ec)) {
    if (!fs::is_directory(d, ec)) return "'" + dir + "' is a file, not a folder";
    std::set<std::string> listed;
    if (std::FILE* f = std::fopen(manifest.c_str(), "re")) {
      char line[4096];
      while (std::fgets(line, sizeof line, f)) {
        std::string name(line);
        while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.pop_back();
        if (!name.empty() && name.find("..") == std::string::npos && name[0] != '/') listed.insert(name);
      }
      std::fclose(f);
    }
    // Every file there must be the earlier report's: nothing else is removed, or kept
    // beside a new report as if it were part of it.
    for (fs::recursive_directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->is_directory(ec)) continue;
      const std::string rel = fs::relative(it->path(), d, ec).generic_string();
      if (rel != kManifest && !listed.count(rel))
        return "'" + dir + "' holds files no earlier report wrote (such as '" + rel + "'): give a new or empty folder";
    }
    if (ec) return "cannot list '" + dir + "': " + ec.message();
    for (const std::string& rel : listed) fs::remove(d / rel, ec);
    fs::remove(manifest, ec);
  }
  fs::create_directories(d / "images", ec);
  if (ec) return "cannot make the folder '" + dir + "/images': " + ec.message();
  return "";
}

void writeDiffReport(const std::string& dir, const std::vector<const DiffRun*>& runs, const std::string& title, const std::string& json) {
  int worstCode = 0;
  for (const DiffRun* run : runs) worstCode = std::max(worstCode, run->worst());
  const DiffVerdict worst = static_cast<DiffVerdict>(worstCode);
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html(title) + ": " +
                     std::string(verdictName(worst)) + "</title><style>" + kStyle + "</style></head><body>\n";
  page += "<h1>" + html(title) + " <span class=\"badge " + verdictClass(worst) + "\" id=\"verdict\">" + verdictName(worst) + "</span></h1>\n";
  const bool many = runs.size() > 1 || (runs.size() == 1 && !runs[0]->name.empty());
  bool anySequence = false;
  for (const DiffRun* run : runs) anySequence |= run->sequence();
  if (many) {
    // The tests, the worst first, each linked to its section.
    std::vector<size_t> order(runs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return runs[x]->worst() > runs[y]->worst(); });
    page += "<ul id=\"tests\">";
    for (size_t i : order) {
      const DiffVerdict v = static_cast<DiffVerdict>(runs[i]->worst());
      page += "<li><a href=\"#test-" + std::to_string(i) + "\">" + html(runs[i]->name) + "</a> <span class=\"badge " + verdictClass(v) + "\">" +
              verdictName(v) + "</span> " + std::to_string(runs[i]->entries.size()) + " frames, " +
              std::to_string(runs[i]->entries.size() - static_cast<size_t>(runs[i]->count(DiffVerdict::Pass))) + " not passing</li>";
    }
    page += "</ul>\n";
  }
  page += "<p>Heat map of the colour difference: " + legend() + ". Metrics in <a href=\"report.json\">report.json</a>.</p>\n";
  if (anySequence || many)
    page += "<div class=\"controls\"><label><input type=\"checkbox\" id=\"failed-only\" onchange=\"failedOnly(this.checked)\"> "
            "failed only (hide passing frames)</label></div>\n";
  // The worst tests first, as listed above (each keeps its index: its anchors and ids).
  std::vector<size_t> sections(runs.size());
  for (size_t i = 0; i < sections.size(); ++i) sections[i] = i;
  std::stable_sort(sections.begin(), sections.end(), [&](size_t x, size_t y) { return runs[x]->worst() > runs[y]->worst(); });
  for (size_t i : sections) page += section(*runs[i], i, many);
  page += "<pre id=\"selftest\"></pre>\n<script>" + std::string(kScript) + "</script>\n</body></html>\n";

  namespace fs = std::filesystem;
  const fs::path d(dir);
  writeTextAtomically((d / "report.json").string(), json + "\n");
  writeTextAtomically((d / "index.html").string(), page);
  // The manifest: every file the report holds, so that the next report in this folder
  // removes exactly these.
  std::string listed;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_directory(ec)) continue;
    const std::string rel = fs::relative(it->path(), d, ec).generic_string();
    if (rel != kManifest) listed += rel + "\n";
  }
  writeTextAtomically((d / kManifest).string(), listed);
}

}  // namespace spindle::cli
