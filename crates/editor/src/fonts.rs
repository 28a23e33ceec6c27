//! The UI's fonts: egui's default set without its emoji font (NotoEmoji, which
//! `crates/fonts` leaves out of the build: 13 % of the web app's first download; the UI
//! uses none of its glyphs). Hack also backs the proportional font, for the arrows and
//! shapes Ubuntu lacks (→, ▸, ∈, ∪), which egui's default set shows as boxes;
//! emoji-icon-font keeps egui's own icons (⏵, ☐).

use std::sync::Arc;

use egui::{FontData, FontDefinitions, FontFamily, FontTweak};

/// The font set (see the module docs).
pub fn definitions() -> FontDefinitions {
    let mut fonts = FontDefinitions::empty();
    let data = [
        (
            "Ubuntu-Light",
            FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT),
        ),
        (
            "Hack",
            FontData::from_static(epaint_default_fonts::HACK_REGULAR),
        ),
        (
            "emoji-icon-font",
            // egui's own tweak of this font.
            FontData::from_static(epaint_default_fonts::EMOJI_ICON).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    ];
    for (name, font) in data {
        fonts.font_data.insert(name.to_owned(), Arc::new(font));
    }
    let family = |names: &[&str]| names.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>();
    fonts.families.insert(
        FontFamily::Proportional,
        family(&["Ubuntu-Light", "Hack", "emoji-icon-font"]),
    );
    fonts.families.insert(
        FontFamily::Monospace,
        family(&["Hack", "Ubuntu-Light", "emoji-icon-font"]),
    );
    fonts
}

/// Installs [`definitions`] in `ctx`.
pub fn install(ctx: &egui::Context) {
    ctx.set_fonts(definitions());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_character_the_ui_shows_has_a_glyph_in_both_families() {
        let ctx = egui::Context::default();
        install(&ctx);
        let mut out = ctx.run_ui(egui::RawInput::default(), |_| {});
        out.textures_delta.clear();
        // Non-ASCII characters of the UI's strings, and egui's submenu arrow.
        let used = "×−…°·→≤▸²∈α±≈∪–☐⏵✔";
        for family in [FontFamily::Proportional, FontFamily::Monospace] {
            // (`has_glyph` reports a glyph of the face that holds the replacement
            // character, Hack, as missing; the family's character map does not.)
            let missing: String = ctx.fonts_mut(|f| {
                let mut font = f.fonts.font(&family);
                let map = font.characters();
                used.chars().filter(|c| !map.contains_key(c)).collect()
            });
            assert!(missing.is_empty(), "{family:?} lacks {missing:?}");
        }
    }
}
