// Palette PNGs through libpng: OpenCV expands palettes to colours on read and cannot write them,
// but Trans10K-v2 masks and our prediction masks are palette PNGs whose indices are class ids.
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <memory>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"

namespace t4t {

namespace {
struct FileCloser {
  void operator()(FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

void png_error_to_longjmp(png_structp png, png_const_charp msg) {
  auto* err = static_cast<std::string*>(png_get_error_ptr(png));
  if (err) *err = msg ? msg : "unknown libpng error";
  png_longjmp(png, 1);
}
void png_warning_ignore(png_structp, png_const_charp) {}
}  // namespace

cv::Mat read_label_png(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("label image not found: '" + path.string() + "'");
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw Error("cannot open label image '" + path.string() + "'");
  unsigned char sig[8] = {0};
  if (std::fread(sig, 1, 8, file.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw Error("label image '" + path.string() + "' is not a PNG file");
  std::string err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_to_longjmp, png_warning_ignore);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("out of memory reading '" + path.string() + "'");
  }
  cv::Mat out;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("corrupt label image '" + path.string() + "': " + err);
  }
  png_init_io(png, file.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  if (color != PNG_COLOR_TYPE_PALETTE && color != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("label image '" + path.string() + "' has colour channels; expected a palette or grey PNG of class ids");
  }
  if (w == 0 || h == 0 || w > 1u << 15 || h > 1u << 15) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("label image '" + path.string() + "' has an unsupported size");
  }
  if (depth < 8) png_set_packing(png);  // 1/2/4-bit indices become one byte each, values kept
  if (depth == 16) png_set_swap(png);   // PNG is big-endian
  png_read_update_info(png, info);
  out.create(static_cast<int>(h), static_cast<int>(w), depth == 16 ? CV_16UC1 : CV_8UC1);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = out.ptr<png_byte>(static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

void write_palette_png(const fs::path& path, const cv::Mat& ids, const std::vector<cv::Vec3b>& rgb_palette) {
  check(ids.type() == CV_8UC1, "write_palette_png: expected a CV_8UC1 class-id map for '" + path.string() + "'");
  write_atomically(path, [&](const fs::path& tmp) {
    FilePtr file(std::fopen(tmp.c_str(), "wb"));
    if (!file) throw Error("cannot open '" + tmp.string() + "' for writing");
    std::string err;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_to_longjmp, png_warning_ignore);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
      png_destroy_write_struct(&png, &info);
      throw Error("out of memory writing '" + path.string() + "'");
    }
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      throw Error("cannot write '" + path.string() + "': " + err);
    }
    png_init_io(png, file.get());
    png_set_IHDR(png, info, ids.cols, ids.rows, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    std::vector<png_color> palette(256);
    for (int i = 0; i < 256; ++i) {
      cv::Vec3b c = i < static_cast<int>(rgb_palette.size()) ? rgb_palette[i] : cv::Vec3b(0, 0, 0);
      if (i == 255 && rgb_palette.size() <= 255) c = cv::Vec3b(255, 255, 255);  // ignore
      palette[i] = png_color{c[0], c[1], c[2]};
    }
    png_set_PLTE(png, info, palette.data(), 256);
    png_write_info(png, info);
    for (int y = 0; y < ids.rows; ++y) png_write_row(png, const_cast<png_bytep>(ids.ptr<png_byte>(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(file.get()) != 0) throw Error("cannot write '" + path.string() + "' (disk full?)");
  });
}

}  // namespace t4t
