//! Tests of the `.vf` codec (format, u16 quantisation, bit flips).

use super::quantise::{unzigzag, zigzag};
use super::*;

#[test]
fn zigzag_is_a_bijection_on_u16() {
    for d in 0..=u16::MAX {
        assert_eq!(unzigzag(zigzag(d)), d);
    }
    assert_eq!([zigzag(0), zigzag(u16::MAX), zigzag(1), zigzag(0xfffe)], [0, 1, 2, 3]);
}

#[test]
fn every_code_sequence_packs_and_unpacks() {
    let seqs: Vec<Vec<u16>> = vec![
        vec![],
        vec![0, 1, 2, 3, 4, 5],
        vec![U16_INFINITY, 0, U16_INFINITY, 65534, 0, 1],
        (0..=u16::MAX).collect(),
        (0..1000u32).map(|i| (i * 7919 % 65536) as u16).collect(),
    ];
    for codes in seqs {
        for nodes in [1, 2, 3, 1000] {
            let packed = Codes::pack(&codes, nodes);
            assert_eq!(packed.len(), codes.len());
            assert_eq!(packed.unpack(codes.len(), nodes).unwrap(), codes, "{nodes}");
        }
    }
    // smooth codes take the delta form, noise the raw one
    assert!(matches!(Codes::pack(&[10, 11, 12, 12, 13], 5), Codes::Delta(ref b) if b.len() == 5));
    assert!(matches!(Codes::pack(&[0, 40000, 3, 60000], 4), Codes::Raw(ref b) if b.len() == 8));
}

#[test]
fn malformed_delta_codes_are_errors() {
    let bad = |bytes: &[u8], n: usize| Codes::Delta(bytes.to_vec()).unpack(n, n.max(1)).unwrap_err();
    assert!(bad(&[0x80, 0x00], 1).contains("trailing zero"));
    assert!(bad(&[0xff, 0xff, 0x7f], 1).contains("exceeds 0xffff"));
    assert!(bad(&[0x80, 0x80, 0x80, 0x01], 1).contains("longer than 3 bytes"));
    assert!(bad(&[0x01, 0x81], 2).contains("end inside value 1"));
    assert!(bad(&[0x01, 0x01, 0x01], 2).contains("1 delta bytes after"));
    assert!(bad(&[0x01], 2).contains("cannot hold 2 values"));
    assert!(Codes::Raw(vec![0; 3]).unpack(2, 2).unwrap_err().contains("3 code bytes"));
    // the largest canonical delta varint is fine
    assert_eq!(Codes::Delta(vec![0xff, 0xff, 0x03]).unpack(1, 1).unwrap(), vec![unzigzag(0xffff)]);
}
