//! Certificates for the TLS tests, made in the test: an authority and one certificate it
//! signs, for 127.0.0.1 and localhost, used by every peer to listen and to connect (mutual
//! TLS). Nothing here is a secret outside the test's own directory.

use std::path::{Path, PathBuf};

use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};

/// An authority's files: its own certificate, and the peer certificate and key it signed.
pub(crate) struct Authority {
    pub(crate) ca: PathBuf,
    pub(crate) cert: PathBuf,
    pub(crate) key: PathBuf,
}

impl Authority {
    /// The zenoh configuration (JSON5) of a peer that trusts `root` and presents this
    /// authority's certificate, mutual TLS on.
    pub(crate) fn json5(&self, root: &Path) -> String {
        let json = |p: &Path| serde_json::to_string(&p.display().to_string()).unwrap_or_default();
        format!(
            "{{ transport: {{ link: {{ tls: {{ root_ca_certificate: {ca}, listen_private_key: {k}, \
             listen_certificate: {c}, enable_mtls: true, connect_private_key: {k}, \
             connect_certificate: {c} }} }} }} }}",
            ca = json(root),
            k = json(&self.key),
            c = json(&self.cert),
        )
    }

    /// The configuration of a peer of this authority: trusting it, presenting its certificate.
    pub(crate) fn peer(&self) -> String {
        self.json5(&self.ca)
    }
}

/// Makes authority `name` in `dir` (`<name>-ca.pem`, `<name>.pem`, `<name>.key`).
pub(crate) fn authority(dir: &Path, name: &str) -> Result<Authority, String> {
    let e = |e: rcgen::Error| e.to_string();
    let ca_key = KeyPair::generate().map_err(e)?;
    let mut ca = CertificateParams::new(Vec::<String>::new()).map_err(e)?;
    ca.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca.distinguished_name
        .push(DnType::CommonName, format!("{name} authority"));
    ca.key_usages = vec![
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::CrlSign,
        KeyUsagePurpose::DigitalSignature,
    ];
    let ca_cert = ca.self_signed(&ca_key).map_err(e)?;
    let issuer = Issuer::new(ca, ca_key);
    let key = KeyPair::generate().map_err(e)?;
    let mut leaf =
        CertificateParams::new(vec!["127.0.0.1".to_owned(), "localhost".to_owned()]).map_err(e)?;
    leaf.distinguished_name
        .push(DnType::CommonName, format!("{name} peer"));
    leaf.extended_key_usages = vec![
        ExtendedKeyUsagePurpose::ServerAuth,
        ExtendedKeyUsagePurpose::ClientAuth,
    ];
    let cert = leaf.signed_by(&key, &issuer).map_err(e)?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let path = |f: String| dir.join(f);
    let (ca_path, cert_path, key_path) = (
        path(format!("{name}-ca.pem")),
        path(format!("{name}.pem")),
        path(format!("{name}.key")),
    );
    for (p, text) in [
        (&ca_path, ca_cert.pem()),
        (&cert_path, cert.pem()),
        (&key_path, key.serialize_pem()),
    ] {
        std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(Authority {
        ca: ca_path,
        cert: cert_path,
        key: key_path,
    })
}
