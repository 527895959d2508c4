//! The live plots under the viewports: the paper's figure types (fragment
//! count, three largest masses, water retained, mean damage) against time,
//! both models in one chart each.

use super::{Sample, Workbench};
use crate::scenario::ModelKind;
use eframe::egui;

/// The plotted values of a sample: (legend suffix, value) per line.
type SeriesOf = dyn Fn(&Sample) -> Vec<(&'static str, Option<f64>)>;

impl Workbench {
    pub(super) fn plots(&self, ui: &mut egui::Ui) {
        use egui_plot::{Legend, Line, Plot, PlotPoints};
        let width = (ui.available_width() / 4.0 - 8.0).max(120.0);
        // A fixed height: the panel sizes itself to its content, so a height
        // taken from the space left would feed back into the layout.
        let height = 190.0;
        ui.horizontal(|ui| {
            let charts: [(&str, &SeriesOf); 4] = [
                ("fragments (Fig. 4)", &|s| vec![("", Some(s.n_frag))]),
                ("m1, m2, m3 / M (Figs. 5/6)", &|s| {
                    vec![
                        (" m1", Some(s.m[0])),
                        (" m2", Some(s.m[1])),
                        (" m3", Some(s.m[2])),
                    ]
                }),
                ("water in m1..m3 (Fig. 11)", &|s| vec![("", Some(s.water3))]),
                ("mean damage (Fig. 2)", &|s| vec![("", s.damage)]),
            ];
            for (title, values) in charts {
                ui.vertical(|ui| {
                    ui.label(title);
                    Plot::new(title)
                        .include_y(0.0)
                        .include_y(if title.starts_with("fragments") {
                            2.0
                        } else {
                            1.0
                        })
                        .width(width)
                        .height(height - 20.0)
                        .legend(Legend::default())
                        .x_axis_label("t [min]")
                        .show(ui, |plot| {
                            for side in &self.sides {
                                let Some(first) = side.history.first() else {
                                    continue;
                                };
                                for (j, (suffix, _)) in values(first).iter().enumerate() {
                                    let pts: PlotPoints = side
                                        .history
                                        .iter()
                                        .filter_map(|s| values(s)[j].1.map(|v| [s.t_min, v]))
                                        .collect();
                                    let colour = match side.model {
                                        ModelKind::Hydro => egui::Color32::from_rgb(230, 126, 34),
                                        ModelKind::Solid => egui::Color32::from_rgb(52, 152, 219),
                                    };
                                    plot.line(
                                        Line::new(format!("{}{suffix}", side.name()), pts)
                                            .color(colour),
                                    );
                                }
                            }
                        });
                });
            }
        });
    }
}
