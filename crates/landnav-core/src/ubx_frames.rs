//! UBX framing on bytes in memory (Python reads the file): where each whole message is, and
//! what was skipped. The payloads are decoded by the caller.
//!
//! A message is `B5 62 class id len(u16 LE) payload ck_a ck_b`, the Fletcher-8 checksum over
//! class..payload. Bytes between messages (interleaved NMEA, noise) are counted; a message
//! with a bad checksum is counted and the scan resumes two bytes after its sync; a message
//! cut short by the end of the data is counted as truncated and ends the scan.

/// The messages found and the damage counted.
#[derive(Default, Debug)]
pub struct Frames {
    /// byte offset of each message's sync
    pub start: Vec<u64>,
    pub class: Vec<u8>,
    pub id: Vec<u8>,
    pub length: Vec<u32>,
    pub other_bytes: u64,
    pub bad_checksum: u64,
    pub truncated: u64,
    /// byte offsets of the first damaged messages (at most 20)
    pub damaged_at: Vec<u64>,
}

fn checksum(body: &[u8]) -> (u8, u8) {
    let (mut a, mut b) = (0u8, 0u8);
    for &x in body {
        a = a.wrapping_add(x);
        b = b.wrapping_add(a);
    }
    (a, b)
}

pub fn scan(data: &[u8]) -> Frames {
    let mut f = Frames::default();
    let n = data.len();
    let mut i = 0usize;
    let note = |f: &mut Frames, at: usize| {
        if f.damaged_at.len() < 20 {
            f.damaged_at.push(at as u64);
        }
    };
    loop {
        let j = match data[i..].windows(2).position(|w| w == [0xB5, 0x62]) {
            Some(k) => i + k,
            None => {
                f.other_bytes += (n - i) as u64;
                break;
            }
        };
        f.other_bytes += (j - i) as u64;
        if j + 6 > n {
            f.truncated += 1;
            note(&mut f, j);
            break;
        }
        let length = u16::from_le_bytes([data[j + 4], data[j + 5]]) as usize;
        let end = j + 6 + length + 2;
        if end > n {
            f.truncated += 1;
            note(&mut f, j);
            break;
        }
        let (a, b) = checksum(&data[j + 2..end - 2]);
        if (a, b) != (data[end - 2], data[end - 1]) {
            f.bad_checksum += 1;
            note(&mut f, j);
            i = j + 2;
            continue;
        }
        f.start.push(j as u64);
        f.class.push(data[j + 2]);
        f.id.push(data[j + 3]);
        f.length.push(length as u32);
        i = end;
    }
    f
}

/// One sensor's triads from ESF-MEAS: the messages that hold all three axes (index among the
/// messages given, and the signed 24-bit values; a repeated type: its last word), and how many
/// messages held only some axes.
#[derive(Default)]
pub struct Triads {
    pub message: Vec<u32>,
    pub xyz: Vec<[i32; 3]>,
    pub partial: u64,
}

/// ESF-MEAS messages decoded: per message the time tag (ms); the gyro (types 14, 13, 5) and
/// accelerometer (16, 17, 18) triads; every speed (11) and wheel-tick (10) word as (message
/// index, value: the signed speed, the raw 24-bit tick field).
#[derive(Default)]
pub struct EsfMeas {
    pub tag_ms: Vec<u32>,
    pub gyro: Triads,
    pub accel: Triads,
    pub speed: Vec<(u32, i32)>,
    pub tick: Vec<(u32, u32)>,
}

/// Decode the ESF-MEAS messages at `start` (the sync byte; payload at `start + 6`, `length`
/// bytes) in one pass: the payload's tag, flags (numMeas in the top 5 bits, at most what the
/// length holds; a trailing calibTtag is not a data word) and data words. A message too
/// short for its header keeps tag 0 and no words.
pub fn esf_meas(data: &[u8], start: &[u64], length: &[u32]) -> EsfMeas {
    let mut out = EsfMeas {
        tag_ms: Vec::with_capacity(start.len()),
        ..Default::default()
    };
    let u32_at = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    let keep = |t: &mut Triads, i: usize, v: [i32; 3], mask: u8| match mask {
        7 => {
            t.message.push(i as u32);
            t.xyz.push(v);
        }
        0 => {}
        _ => t.partial += 1,
    };
    for (i, (&s, &len)) in start.iter().zip(length).enumerate() {
        let (p, len) = (s as usize + 6, len as usize);
        if len < 8 || p + len > data.len() {
            out.tag_ms.push(0);
            continue;
        }
        out.tag_ms.push(u32_at(p));
        let flags = u16::from_le_bytes([data[p + 4], data[p + 5]]) as usize;
        let n = (flags >> 11).min((len - 8) / 4);
        let (mut g, mut a, mut gm, mut am) = ([0i32; 3], [0i32; 3], 0u8, 0u8);
        for k in 0..n {
            let word = u32_at(p + 8 + 4 * k);
            let field = word & 0xFF_FFFF;
            // sign-extend the 24-bit field
            let signed = ((field << 8) as i32) >> 8;
            match (word >> 24) & 0x3F {
                14 => (g[0], gm) = (signed, gm | 1),
                13 => (g[1], gm) = (signed, gm | 2),
                5 => (g[2], gm) = (signed, gm | 4),
                16 => (a[0], am) = (signed, am | 1),
                17 => (a[1], am) = (signed, am | 2),
                18 => (a[2], am) = (signed, am | 4),
                11 => out.speed.push((i as u32, signed)),
                10 => out.tick.push((i as u32, field)),
                _ => {}
            }
        }
        keep(&mut out.gyro, i, g, gm);
        keep(&mut out.accel, i, a, am);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(class: u8, id: u8, payload: &[u8]) -> Vec<u8> {
        let mut body = vec![class, id, payload.len() as u8, 0];
        body.extend_from_slice(payload);
        let (a, b) = checksum(&body);
        let mut m = vec![0xB5, 0x62];
        m.extend(body);
        m.extend([a, b]);
        m
    }

    #[test]
    fn finds_messages_and_counts_the_damage() {
        let good = msg(0x10, 0x02, &[1, 2, 3, 4, 5, 6, 7, 8]);
        let mut bad = msg(0x01, 0x07, &[9; 4]);
        let k = bad.len() - 1;
        bad[k] ^= 0xFF;
        let mut data = b"$GPGGA,1*00\r\n".to_vec();
        data.extend(&good);
        data.extend(&bad);
        data.extend(&good);
        data.extend(&good[..good.len() - 3]);
        let f = scan(&data);
        assert_eq!(f.start, vec![13, (13 + good.len() + bad.len()) as u64]);
        assert_eq!((f.class[0], f.id[0], f.length[0]), (0x10, 0x02, 8));
        assert_eq!((f.bad_checksum, f.truncated), (1, 1));
        // the NMEA line and the bad message's bytes after its sync
        assert_eq!(f.other_bytes, 13 + (bad.len() - 2) as u64);
        assert_eq!(f.damaged_at.len(), 2);
    }

    #[test]
    fn esf_meas_reads_tag_count_and_words() {
        // tag 514157, flags numMeas 4 with calibTtag (the real F9R gyro message), 5 words
        let payload: Vec<u8> = [
            0x6d, 0xd8, 0x07, 0x00, 0x18, 0x20, 0x00, 0x00, 0xcd, 0x06, 0x00, 0x0e, 0xe4, 0xfe,
            0xff, 0x0d, 0x03, 0xfa, 0xff, 0x05, 0x09, 0x0b, 0x00, 0x0c, 0x6d, 0xd8, 0x07, 0x00,
        ]
        .to_vec();
        let m = msg(0x10, 0x02, &payload);
        let f = scan(&m);
        let e = esf_meas(&m, &f.start, &f.length);
        assert_eq!(e.tag_ms, vec![514157]);
        // the gyro's three words (0x06cd, -0x011c, -0x05fd; the 4th, type 12, a temperature
        // word, is not an axis; the calibTtag after numMeas is not read)
        assert_eq!(
            (e.gyro.message.clone(), e.gyro.xyz.clone()),
            (vec![0], vec![[0x06cd, -0x011c, -0x05fd]])
        );
        assert_eq!(
            (e.accel.message.len(), e.accel.partial, e.gyro.partial),
            (0, 0, 0)
        );
    }
}
