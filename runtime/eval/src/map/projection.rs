//! The projection of longitude/latitude maps: a transverse Mercator on the WGS84 ellipsoid whose origin
//! (central meridian and latitude of origin) is the centre of the map, with scale 1 and no false
//! easting or northing, so the map's centre is `(0, 0)` and `x` east, `y` north are metres on the ground.
//!
//! Why this projection: it is conformal and true to scale along its central meridian, within 1e-5 of
//! true scale everywhere within 20 km of it, so distances on a StaR Map's grid are metres on the ground;
//! and every GIS names it exactly (EPSG method 9807, PROJ `tmerc`, GeoTIFF `CT_TransverseMercator`), so a
//! GeoTIFF written in this frame overlays the map it came from (`geotiff.rs` writes these parameters as
//! GeoKeys). An equirectangular frame would be simpler but PROJ before 9.8 computes it on a sphere,
//! which would misplace the grid by metres.
//!
//! The formulas are Krüger's series in the third flattening `n` to order `n^4` (as in Karney, "Transverse
//! Mercator with an accuracy of a few nanometres", 2011, eqs. 7, 11, 35-36): forward, the conformal
//! latitude `χ` from `φ`, then `ξ' = atan2(tan χ, cos Δλ)`, `η' = asinh(sin Δλ / sqrt(tan²χ + cos²Δλ))`,
//! then `ξ = ξ' + Σ α_j sin 2jξ' cosh 2jη'`, `η = η' + Σ α_j cos 2jξ' sinh 2jη'`, `x = A η`,
//! `y = A (ξ - ξ0)` with `A` the rectifying radius and `ξ0` the `ξ` of the origin. The inverse runs
//! the same steps backwards with the `β` and `δ` series. Within a few hundred kilometres of the central
//! meridian both directions are accurate to well below a millimetre, and the round trip to nanometres.

use super::MapError;

/// WGS84 semi-major axis (m) and flattening.
const WGS84_A: f64 = 6_378_137.0;
const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// The transverse Mercator centred on `(lon0, lat0)` (degrees, WGS84), the frame of a longitude/latitude map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalTransverseMercator {
    pub lon0: f64,
    pub lat0: f64,
    /// `A ξ0`: the northing of the origin on the equator-based projection, subtracted from every `y`.
    origin_northing: f64,
}

/// The series coefficients, computed once from the flattening.
struct Series {
    rectifying_radius: f64,
    /// `2 sqrt(n) / (1 + n)`: the eccentricity `e` (the conformal latitude needs `atanh(e sin φ)`).
    eccentricity: f64,
    alpha: [f64; 4],
    beta: [f64; 4],
    delta: [f64; 4],
}

fn series() -> Series {
    let n = WGS84_F / (2.0 - WGS84_F);
    let (n2, n3, n4) = (n * n, n * n * n, n * n * n * n);
    Series {
        rectifying_radius: WGS84_A / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0),
        eccentricity: (WGS84_F * (2.0 - WGS84_F)).sqrt(),
        alpha: [
            n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0,
            13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0,
            61.0 * n3 / 240.0 - 103.0 * n4 / 140.0,
            49561.0 * n4 / 161_280.0,
        ],
        beta: [
            n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0 - n4 / 360.0,
            n2 / 48.0 + n3 / 15.0 - 437.0 * n4 / 1440.0,
            17.0 * n3 / 480.0 - 37.0 * n4 / 840.0,
            4397.0 * n4 / 161_280.0,
        ],
        delta: [
            2.0 * n - 2.0 * n2 / 3.0 - 2.0 * n3 + 116.0 * n4 / 45.0,
            7.0 * n2 / 3.0 - 8.0 * n3 / 5.0 - 227.0 * n4 / 45.0,
            56.0 * n3 / 15.0 - 136.0 * n4 / 35.0,
            4279.0 * n4 / 630.0,
        ],
    }
}

/// `(ξ, η)` of a point `Δλ` (radians) from the central meridian at latitude `φ` (radians).
fn forward_xi_eta(series: &Series, phi: f64, delta_lambda: f64) -> (f64, f64) {
    let e = series.eccentricity;
    // tan χ of the conformal latitude, without the poles' infinities.
    let tau = phi.tan();
    let sigma = (e * (e * tau / tau.hypot(1.0)).atanh()).sinh();
    let tan_chi = tau * sigma.hypot(1.0) - sigma * tau.hypot(1.0);
    let xi_prime = tan_chi.atan2(delta_lambda.cos());
    let eta_prime = (delta_lambda.sin() / tan_chi.hypot(delta_lambda.cos())).asinh();
    let (mut xi, mut eta) = (xi_prime, eta_prime);
    for (j, alpha) in series.alpha.iter().enumerate() {
        let k = 2.0 * (j + 1) as f64;
        xi += alpha * (k * xi_prime).sin() * (k * eta_prime).cosh();
        eta += alpha * (k * xi_prime).cos() * (k * eta_prime).sinh();
    }
    (xi, eta)
}

impl LocalTransverseMercator {
    /// The projection centred on `(lon0, lat0)` degrees; refused unless both are finite, the longitude
    /// in [-180, 180] and the latitude strictly between the poles.
    pub fn new(lon0: f64, lat0: f64) -> Result<LocalTransverseMercator, MapError> {
        let in_range = (-180.0..=180.0).contains(&lon0) && lat0.abs() < 90.0;
        if !(lon0.is_finite() && lat0.is_finite() && in_range) {
            return Err(MapError::new(format!(
                "the projection origin ({lon0}, {lat0}) is not a longitude/latitude in degrees"
            )));
        }
        let series = series();
        let (xi0, _) = forward_xi_eta(&series, lat0.to_radians(), 0.0);
        Ok(LocalTransverseMercator {
            lon0,
            lat0,
            origin_northing: series.rectifying_radius * xi0,
        })
    }

    /// `[x, y]` metres of `[lon, lat]` degrees.
    pub fn forward(&self, [lon, lat]: [f64; 2]) -> [f64; 2] {
        let series = series();
        let delta_lambda = wrap_degrees(lon - self.lon0).to_radians();
        let (xi, eta) = forward_xi_eta(&series, lat.to_radians(), delta_lambda);
        [
            series.rectifying_radius * eta,
            series.rectifying_radius * xi - self.origin_northing,
        ]
    }

    /// `[lon, lat]` degrees of `[x, y]` metres.
    pub fn inverse(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let series = series();
        let xi = (y + self.origin_northing) / series.rectifying_radius;
        let eta = x / series.rectifying_radius;
        let (mut xi_prime, mut eta_prime) = (xi, eta);
        for (j, beta) in series.beta.iter().enumerate() {
            let k = 2.0 * (j + 1) as f64;
            xi_prime -= beta * (k * xi).sin() * (k * eta).cosh();
            eta_prime -= beta * (k * xi).cos() * (k * eta).sinh();
        }
        let chi = (xi_prime.sin() / eta_prime.cosh()).asin();
        let mut phi = chi;
        for (j, delta) in series.delta.iter().enumerate() {
            phi += delta * (2.0 * (j + 1) as f64 * chi).sin();
        }
        let lambda = eta_prime.sinh().atan2(xi_prime.cos());
        [
            wrap_degrees(self.lon0 + lambda.to_degrees()),
            phi.to_degrees(),
        ]
    }
}

/// An angle in degrees brought into (-180, 180].
fn wrap_degrees(angle: f64) -> f64 {
    let wrapped = (angle + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 {
        180.0
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_origin_is_zero_and_the_meridian_is_true_to_scale() -> Result<(), MapError> {
        let projection = LocalTransverseMercator::new(11.5, 48.1)?;
        let [x, y] = projection.forward([11.5, 48.1]);
        assert!(x.abs() < 1e-9 && y.abs() < 1e-9, "{x} {y}");
        // One arc second of latitude at 48.1° N is 30.88 m of meridian (M = a(1-e²)/(1-e² sin²φ)^1.5).
        let [_, north] = projection.forward([11.5, 48.1 + 1.0 / 3600.0]);
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let phi = 48.1f64.to_radians();
        let meridional = WGS84_A * (1.0 - e2) / (1.0 - e2 * phi.sin().powi(2)).powf(1.5);
        let expected = meridional * (1.0 / 3600.0f64).to_radians();
        assert!((north - expected).abs() < 1e-4, "{north} vs {expected}");
        // And along the parallel, one arc second of longitude is N cos φ dλ at first order.
        let [east, _] = projection.forward([11.5 + 1.0 / 3600.0, 48.1]);
        let prime_vertical = WGS84_A / (1.0 - e2 * phi.sin().powi(2)).sqrt();
        let expected = prime_vertical * phi.cos() * (1.0 / 3600.0f64).to_radians();
        assert!((east - expected).abs() < 1e-4, "{east} vs {expected}");
        Ok(())
    }

    /// A known value: UTM zone 32's projection (central meridian 9° E, scale 0.9996, false easting
    /// 500 km) of 10° E, 50° N is 571 666.45 E, 5 539 109.82 N (EPSG:32632, as PROJ gives it).
    #[test]
    fn agrees_with_utm_when_scaled() -> Result<(), MapError> {
        let projection = LocalTransverseMercator::new(9.0, 0.0)?;
        let [x, y] = projection.forward([10.0, 50.0]);
        let (easting, northing) = (500_000.0 + 0.9996 * x, 0.9996 * y);
        assert!((easting - 571_666.45).abs() < 0.01, "{easting}");
        assert!((northing - 5_539_109.82).abs() < 0.01, "{northing}");
        Ok(())
    }

    #[test]
    fn the_inverse_undoes_the_forward() -> Result<(), MapError> {
        for (lon0, lat0) in [(11.5, 48.1), (-122.4, 37.8), (179.99, -60.0), (0.0, 0.0)] {
            let projection = LocalTransverseMercator::new(lon0, lat0)?;
            for (dlon, dlat) in [(0.01, 0.02), (-0.2, 0.1), (0.3, -0.25), (0.0, 0.0)] {
                let point = [wrap_degrees(lon0 + dlon), lat0 + dlat];
                let back = projection.inverse(projection.forward(point));
                assert!(
                    (back[0] - point[0]).abs() < 1e-10 && (back[1] - point[1]).abs() < 1e-10,
                    "{point:?} -> {back:?}"
                );
            }
        }
        Ok(())
    }

    #[test]
    fn refuses_origins_that_are_not_degrees() {
        assert!(LocalTransverseMercator::new(200.0, 0.0).is_err());
        assert!(LocalTransverseMercator::new(0.0, 90.0).is_err());
        assert!(LocalTransverseMercator::new(f64::NAN, 0.0).is_err());
    }
}
