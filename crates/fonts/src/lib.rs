//! egui's built-in fonts (the crate `epaint_default_fonts` 0.36.2, which this one
//! replaces through `[patch.crates-io]` in the root Cargo.toml), without NotoEmoji.
//!
//! egui's default font set names four fonts. NotoEmoji, 420 KB of black-and-white emoji
//! that compress to 290 KB, was 13 % of what a first visit to the web app downloaded,
//! and nothing in the editor draws an emoji. Its name stays, bound to the icon font, so
//! egui's default set still loads; the editor installs its own set (`cactus_editor::fonts`).
//! The font files and their licences are copied unchanged from epaint_default_fonts:
//! Ubuntu Light (Ubuntu Font Licence, `fonts/UFL.txt`), Hack (MIT and Bitstream Vera,
//! `fonts/Hack-Regular.txt`), emoji-icon-font (MIT, `fonts/emoji-icon-font-mit-license.txt`).

// Statics, not consts: every crate that uses a const byte string gets its own copy of it
// (egui's default set and the editor's both name these), a static is stored once.
static HACK_BYTES: [u8; include_bytes!("../fonts/Hack-Regular.ttf").len()] =
    *include_bytes!("../fonts/Hack-Regular.ttf");
static UBUNTU_BYTES: [u8; include_bytes!("../fonts/Ubuntu-Light.ttf").len()] =
    *include_bytes!("../fonts/Ubuntu-Light.ttf");
static EMOJI_ICON_BYTES: [u8; include_bytes!("../fonts/emoji-icon-font.ttf").len()] =
    *include_bytes!("../fonts/emoji-icon-font.ttf");

/// Hack Regular, a typeface for source code (egui's monospace font).
pub static HACK_REGULAR: &[u8] = &HACK_BYTES;

/// Ubuntu Light (egui's proportional font).
pub static UBUNTU_LIGHT: &[u8] = &UBUNTU_BYTES;

/// emoji-icon-font: icons in standard Unicode planes (egui's ⏵, ☐ and the like).
pub static EMOJI_ICON: &[u8] = &EMOJI_ICON_BYTES;

/// Not NotoEmoji: the icon font again (the same bytes, stored once), so that egui's
/// default set, which names NotoEmoji, still loads.
pub static NOTO_EMOJI_REGULAR: &[u8] = &EMOJI_ICON_BYTES;
