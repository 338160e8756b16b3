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

/// The time tag and data words of ESF-MEAS messages (their payload at `start + 6`, `length`
/// bytes): per message the tag (ms) and the number of words taken (numMeas from the flags, at
/// most what the length holds; a trailing calibTtag is not a data word), and all words in a row.
pub fn esf_meas_words(
    data: &[u8],
    start: &[u64],
    length: &[u32],
) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut tags = Vec::with_capacity(start.len());
    let mut counts = Vec::with_capacity(start.len());
    let mut words = Vec::with_capacity(start.len() * 4);
    let u32_at = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    for (&s, &len) in start.iter().zip(length) {
        let p = s as usize + 6;
        let len = len as usize;
        if len < 8 || p + len > data.len() {
            tags.push(0);
            counts.push(0);
            continue;
        }
        tags.push(u32_at(p));
        let flags = u16::from_le_bytes([data[p + 4], data[p + 5]]) as usize;
        let n = (flags >> 11).min((len - 8) / 4);
        counts.push(n as u32);
        for k in 0..n {
            words.push(u32_at(p + 8 + 4 * k));
        }
    }
    (tags, counts, words)
}

/// ESF-MEAS messages decoded: per message the time tag (ms), the gyro (types 14, 13, 5) and
/// accelerometer (16, 17, 18) words as signed 24-bit values (a repeated type: its last word)
/// with a bit mask of the axes present, and every speed (11) and wheel-tick (10) word as
/// (message index, raw 24-bit field).
#[derive(Default)]
pub struct EsfMeas {
    pub tag_ms: Vec<u32>,
    pub gyro: Vec<[i32; 3]>,
    pub gyro_axes: Vec<u8>,
    pub accel: Vec<[i32; 3]>,
    pub accel_axes: Vec<u8>,
    pub speed: Vec<(u32, i32)>,
    pub tick: Vec<(u32, u32)>,
}

pub fn esf_meas(data: &[u8], start: &[u64], length: &[u32]) -> EsfMeas {
    let mut out = EsfMeas::default();
    let (tags, counts, words) = esf_meas_words(data, start, length);
    let mut w = words.iter();
    for (i, (&tag, &n)) in tags.iter().zip(&counts).enumerate() {
        let (mut g, mut a, mut gm, mut am) = ([0i32; 3], [0i32; 3], 0u8, 0u8);
        for _ in 0..n {
            let word = *w.next().unwrap_or(&0);
            let field = word & 0xFF_FFFF;
            let signed = if field & 0x80_0000 != 0 {
                field as i32 - (1 << 24)
            } else {
                field as i32
            };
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
        out.tag_ms.push(tag);
        out.gyro.push(g);
        out.gyro_axes.push(gm);
        out.accel.push(a);
        out.accel_axes.push(am);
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
    fn esf_meas_words_read_tag_count_and_words() {
        // tag 514157, flags numMeas 4 with calibTtag (the real F9R gyro message), 5 words
        let payload: Vec<u8> = [
            0x6d, 0xd8, 0x07, 0x00, 0x18, 0x20, 0x00, 0x00, 0xcd, 0x06, 0x00, 0x0e, 0xe4, 0xfe,
            0xff, 0x0d, 0x03, 0xfa, 0xff, 0x05, 0x09, 0x0b, 0x00, 0x0c, 0x6d, 0xd8, 0x07, 0x00,
        ]
        .to_vec();
        let m = msg(0x10, 0x02, &payload);
        let f = scan(&m);
        let (tags, counts, words) = esf_meas_words(&m, &f.start, &f.length);
        assert_eq!((tags, counts), (vec![514157], vec![4]));
        assert_eq!(words[0], 0x0e00_06cd);
        assert_eq!(words.len(), 4);
    }
}
